"""mdle: the Motion Description Language MDLe for nonholonomic robots.

Write, run, optimise, plan with and certify motion programs (Manikonda,
Krishnaprasad and Hendler, 1995) from Python, with the C++ libraries of the
``mdle`` command underneath::

    import mdle
    program = mdle.load_program("hello.mdle")
    run = program.execute()                  # run.final, run.trajectory (numpy)
    disks = mdle.Disks.load("free.json")
    cert = mdle.verify(program, disks, initial_box=[0.02, 0.02, 0.01])
    cert.verdict                             # 'certified', 'violated' or 'unknown'

Bad input raises :class:`InputError` (with ``file``, ``line``, ``column`` and
``field``); a bug in mdle raises :class:`InternalError`. Long calls release
the GIL, so threads run in parallel; every object pickles through its JSON
form. :mod:`mdle.campaign` maps runs over many cases on Dask.
"""

from __future__ import annotations

import json as _json
import math
import os as _os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as _np

from . import _mdle
from ._mdle import InputError, InternalError

__all__ = [
    "InputError", "InternalError", "Program", "Execution", "Case", "Run", "Disks",
    "Certificate", "Recheck", "OptimiseResult", "load_program", "load_case", "generate_case",
    "plan", "optimise", "verify", "recheck", "sense",
]
__version__ = "0.1.0"

PathLike = Union[str, "_os.PathLike[str]"]


def _rebuild_input_error(text: str, attributes: Dict[str, Any]) -> "InputError":
    error = InputError(text)
    for name, value in attributes.items():
        setattr(error, name, value)
    return error


def _reduce_input_error(self):
    # An InputError crosses processes (Dask, multiprocessing) with where it points.
    names = ("message", "file", "line", "column", "field")
    return (_rebuild_input_error, (str(self), {n: getattr(self, n) for n in names if hasattr(self, n)}))


InputError.__reduce__ = _reduce_input_error


def _is_path(value: Any) -> bool:
    """Whether `value` names a file rather than holding a program's text."""
    if isinstance(value, _os.PathLike):
        return True
    return isinstance(value, str) and "\n" not in value and not value.lstrip().startswith("{")


class Program:
    """A motion program: a model, a start, lambda, an alphabet of atoms and a plan.

    Build one with :func:`load_program` (a ``.mdle`` file, an ``mdle-plan/1``
    file, or their text) or :meth:`Program.from_json`. A program is immutable;
    it pickles as its ``mdle-plan/1`` JSON.
    """

    __slots__ = ("_p",)

    def __init__(self, handle: "_mdle.Program") -> None:
        self._p = handle

    @classmethod
    def from_json(cls, doc: Union[str, Mapping[str, Any]], file: str = "") -> "Program":
        """Builds a program from an ``mdle-plan/1`` document (a dict or JSON text).

        :raises InputError: naming the field that is wrong.
        """
        return cls(_mdle.program_from_json(doc, file))

    def to_text(self) -> str:
        """The program in the ``.mdle`` language (as ``mdle fmt`` writes it)."""
        return self._p.to_text()

    def to_json(self) -> Dict[str, Any]:
        """The program as an ``mdle-plan/1`` document (a dict)."""
        return _json.loads(self._p.to_json_text())

    @property
    def model(self) -> str:
        """The robot model's name, e.g. ``'unicycle'`` or ``'car'``."""
        return self._p.model

    @property
    def state_names(self) -> List[str]:
        """The model's state variables, in order (the trajectory's columns after ``t``)."""
        return list(self._p.state_names)

    @property
    def control_names(self) -> List[str]:
        """The model's controls, in order."""
        return list(self._p.control_names)

    @property
    def start(self) -> List[float]:
        """The start state, one number per state variable."""
        return list(self._p.start)

    @property
    def lambda_(self) -> float:
        """lambda, in seconds per atom, of Pi = T + lambda |pi|."""
        return self._p.lambda_

    @property
    def atoms(self) -> int:
        """The number of scaled atoms in the plan, as written."""
        return self._p.atoms

    def execute(self, start: Optional[Sequence[float]] = None, world: Optional["Case"] = None,
                retrace: bool = False, sample_dt: float = 0.01) -> "Execution":
        """Runs the program on its kinetic state machine (as ``mdle exec``).

        :param start: a start state instead of the program's (one number per state).
        :param world: a :class:`Case` whose robot's range sensors feed ``eye``,
            ``body``, ``tail`` and ``ofd``; without one every sensor reads +inf.
        :param retrace: then run the retrace (the executed atoms reversed, -alpha)
            and return it as ``result.retrace`` (with ``miss``, its distance from the start).
        :param sample_dt: trajectory sampling in seconds (switches are always sampled; 0: only them).
        :returns: an :class:`Execution`: ``final``, ``length`` (|pi|), ``duration``
            (T(pi)), ``performance`` (Pi), ``executed`` and ``trajectory``.
        :raises InputError: for a start of the wrong size or a bad program.
        """
        d = _mdle.execute(self._p, None if start is None else [float(v) for v in start],
                          None if world is None else world._c, bool(retrace), float(sample_dt))
        return Execution(d, self.state_names)

    def __reduce__(self):
        return (Program.from_json, (self._p.to_json_text(), self._p.file))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Program) and self._p.to_json_text() == other._p.to_json_text()

    def __hash__(self) -> int:
        return hash(self._p.to_json_text())

    def __repr__(self) -> str:
        return f"<mdle.Program {self.model}, {self.atoms} scaled atoms>"


class Execution:
    """One run of a program: what ``mdle exec --json`` prints, with the trajectory.

    Attributes: ``final`` (dict state name -> value), ``length`` (|pi|, atoms
    run for t > 0), ``skipped``, ``duration`` (T(pi), s), ``performance``
    (Pi = T + lambda |pi|), ``executed`` (one dict per atom run: behaviour,
    name, alpha, beta, duration, ended_by), ``trajectory`` (float64 array of
    shape (N, 1 + n): columns ``columns``), ``time_limit_hit``, and
    ``retrace`` (an Execution with ``miss``) or None.
    """

    def __init__(self, d: Dict[str, Any], state_names: Sequence[str]) -> None:
        self.final: Dict[str, float] = d["final"]
        self.length: int = d["length"]
        self.skipped: int = d["skipped"]
        self.duration: float = d["duration"]
        self.performance: float = d["performance"]
        self.time_limit_hit: bool = bool(d.get("time_limit_hit", False))
        self.executed: List[Dict[str, Any]] = [
            {"behaviour": a["behaviour"], "name": a["atom"], "alpha": a["alpha"], "beta": a["beta"],
             "duration": a["duration"], "ended_by": a["ended_by"]} for a in d["executed"]]
        self.trajectory: _np.ndarray = d["trajectory"]
        self.columns: List[str] = ["t", *state_names]
        self.miss: Optional[float] = d.get("miss")
        self.retrace: Optional[Execution] = (
            Execution(d["retrace"], state_names) if "retrace" in d else None)

    def __repr__(self) -> str:
        return (f"<mdle.Execution |pi| = {self.length}, T = {self.duration:.6g} s, "
                f"Pi = {self.performance:.6g}>")


def load_program(path_or_text: Union[PathLike, str]) -> Program:
    """Reads a program: a path to a ``.mdle`` or ``mdle-plan/1`` file, or the text itself.

    A string with a newline or starting with ``{`` is read as text, anything
    else as a path.

    :raises InputError: naming the file, line and column (or JSON field) that is wrong.
    """
    if _is_path(path_or_text):
        return Program(_mdle.load_program(_os.fspath(path_or_text)))
    return Program(_mdle.program_from_text(path_or_text, "<string>"))


class Case:
    """A world and a task (``mdle-case/1``): bounds, obstacles, robot, start, goal, planner settings.

    Build one with :func:`load_case`, :meth:`Case.from_json` or
    :func:`generate_case`; it pickles as its JSON.
    """

    __slots__ = ("_c", "file")

    def __init__(self, handle: "_mdle.Case", file: str = "") -> None:
        self._c = handle
        self.file = file  # relative planner.alphabet paths are read beside it

    @classmethod
    def from_json(cls, doc: Union[str, Mapping[str, Any]], file: str = "") -> "Case":
        """Builds a case from an ``mdle-case/1`` document (dict or JSON text).

        :raises InputError: naming the field that is wrong.
        """
        return cls(_mdle.case_from_json(doc, file), file)

    def to_json(self) -> Dict[str, Any]:
        """The case with every default written out (an ``mdle-case/1`` dict)."""
        return _json.loads(self._c.to_json_text())

    def save(self, path: PathLike) -> None:
        """Writes the case as an ``mdle-case/1`` file."""
        with open(path, "w", encoding="utf-8") as f:
            _json.dump(self.to_json(), f, indent=1)
            f.write("\n")

    @property
    def name(self) -> str:
        """The case's name ('' when it has none)."""
        return self._c.name

    @property
    def model(self) -> str:
        """The robot's model, ``'unicycle'`` or ``'car'``."""
        return self._c.model

    @property
    def start(self) -> List[float]:
        """The start pose [x, y, theta]."""
        return list(self._c.start)

    @property
    def goal(self) -> List[float]:
        """The goal [x, y, tolerance]."""
        return list(self._c.goal)

    @property
    def bounds(self) -> List[float]:
        """The walls [x0, y0, x1, y1]."""
        return list(self._c.bounds)

    def __reduce__(self):
        return (Case.from_json, (self._c.to_json_text(), self.file))

    def __repr__(self) -> str:
        return f"<mdle.Case {self.name or self.file or '(unnamed)'}, {self.model}>"


def load_case(path: PathLike) -> Case:
    """Reads an ``mdle-case/1`` file.

    :raises InputError: naming the file and field that is wrong.
    """
    p = _os.fspath(path)
    return Case(_mdle.load_case(p), p)


def generate_case(seed: int = 1, width: float = 20.0, height: float = 20.0, obstacles: int = 20,
                  circle_fraction: float = 0.5, min_radius: float = 0.3, max_radius: float = 1.5,
                  min_gap: float = 0.5, model: str = "unicycle") -> Case:
    """A seeded random world: start near the lower-left corner, goal near the upper-right.

    The same arguments give the same case; fewer obstacles than asked when
    they do not fit; solvability is not guaranteed.
    """
    return Case(_mdle.generate_case(int(seed), float(width), float(height), int(obstacles),
                                    float(circle_fraction), float(min_radius), float(max_radius),
                                    float(min_gap), str(model)))


class Run:
    """One run of the reactive planner: the fields of ``mdle run --json``'s ``runs``.

    Attributes: ``reached``, ``status``, ``path_length``, ``duration``,
    ``plan_length``, ``performance``, ``partial_plans``, ``disks``,
    ``min_clearance``, ``collisions``, ``unsafe_disks``, ``wall_ms``, ``ratio``
    and the rest of ``figures`` (the dict of every field); ``trajectory`` (float64
    array (N, 4): t, x, y, theta); ``executed`` (the :class:`Program` of the atoms
    run, or None) and ``certificate_disks`` (:class:`Disks` the executed plan
    should stay in, or None).
    """

    def __init__(self, d: Dict[str, Any]) -> None:
        self.trajectory: _np.ndarray = d.pop("trajectory")
        executed = d.pop("executed")
        disks = d.pop("certificate_disks")
        self.executed: Optional[Program] = None if executed is None else Program(executed)
        self.certificate_disks: Optional[Disks] = None if disks is None else Disks(disks)
        self.figures: Dict[str, Any] = d

    def __getattr__(self, name: str) -> Any:
        figures = self.__dict__.get("figures")
        if figures is not None and name in figures:
            return figures[name]
        raise AttributeError(name)

    def __reduce__(self):
        return (_run_from_state, (dict(self.figures), self.trajectory, self.executed,
                                  self.certificate_disks))

    def __repr__(self) -> str:
        return (f"<mdle.Run {self.figures.get('status')}, path {self.figures.get('path_length', 0):.3f} m, "
                f"|pi| {self.figures.get('plan_length')}>")


def _run_from_state(figures, trajectory, executed, disks) -> Run:
    r = Run.__new__(Run)
    r.figures, r.trajectory, r.executed, r.certificate_disks = figures, trajectory, executed, disks
    return r


def plan(case: Union[Case, PathLike], runs: int = 2, optimiser: Optional[str] = None,
         **options: Any) -> List[Run]:
    """Runs the reactive planner (paper section 3) on a case, as ``mdle run CASE --runs N``.

    Each run after the first starts with the world model of the earlier ones
    (section 3.4's learning).

    :param case: a :class:`Case` or a path to an ``mdle-case/1`` file.
    :param runs: how many times to repeat the task (>= 1).
    :param optimiser: ``closed-form``, ``ipopt``, ``nlopt`` or ``nlopt-cobyla``
        (default: the case's ``planner.optimiser``).
    :param options: keys of the case's ``planner`` object to override, e.g.
        ``max_time=60``, ``strategy="paper"``, ``lambda_=0.2`` (a trailing ``_``
        is dropped, for Python's keywords); checked as the file's keys are.
    :returns: one :class:`Run` per run, with the same fields as ``mdle run --json``.
    :raises InputError: for a bad case or option (an unknown key names ``planner.KEY``).
    """
    if not isinstance(case, Case):
        case = load_case(case)
    if options:
        doc = case.to_json()
        doc.setdefault("planner", {}).update({k[:-1] if k.endswith("_") else k: v for k, v in options.items()})
        case = Case.from_json(doc, case.file)
    return [Run(d) for d in _mdle.plan(case._c, int(runs), optimiser or "", case.file)]


class Disks:
    """A union of disks with their links (``mdle-disks/1``), the free space a plan must stay in.

    ``Disks(centres, radii, links=None)`` builds one from an (n, 2) array of
    centres and an (n,) array of radii (links computed when None);
    :meth:`load` reads a file. ``centres`` and ``radii`` give float64 arrays back.
    """

    __slots__ = ("_d",)

    def __init__(self, centres: Any, radii: Any = None,
                 links: Optional[Iterable[Sequence[int]]] = None) -> None:
        if isinstance(centres, _mdle.Disks):
            self._d = centres
            return
        if radii is None:
            raise TypeError("Disks(centres, radii): radii missing")
        c = _np.asarray(centres, dtype=_np.float64)
        if c.ndim == 1 and c.size == 0:
            c = c.reshape(0, 2)
        self._d = _mdle.disks_from_arrays(c, _np.asarray(radii, dtype=_np.float64),
                                          None if links is None else [list(map(int, l)) for l in links])

    @classmethod
    def load(cls, path: PathLike) -> "Disks":
        """Reads an ``mdle-disks/1`` file. :raises InputError: naming the file and field."""
        return cls(_mdle.load_disks(_os.fspath(path)))

    @classmethod
    def from_json(cls, doc: Union[str, Mapping[str, Any]], file: str = "") -> "Disks":
        """Builds disks from an ``mdle-disks/1`` document (dict or JSON text)."""
        return cls(_mdle.disks_from_json(doc, file))

    def to_json(self) -> Dict[str, Any]:
        """The ``mdle-disks/1`` document (a dict)."""
        return _json.loads(self._d.to_json_text())

    def save(self, path: PathLike) -> None:
        """Writes an ``mdle-disks/1`` file."""
        with open(path, "w", encoding="utf-8") as f:
            _json.dump(self.to_json(), f, indent=2)
            f.write("\n")

    @property
    def centres(self) -> _np.ndarray:
        """The centres, a float64 array of shape (n, 2)."""
        return self._d.centres()

    @property
    def radii(self) -> _np.ndarray:
        """The radii, a float64 array of shape (n,)."""
        return self._d.radii()

    @property
    def links(self) -> List[tuple]:
        """Pairs (i, j), i < j, of overlapping disks."""
        return [tuple(l) for l in self._d.links()]

    def __len__(self) -> int:
        return len(self._d)

    def __reduce__(self):
        return (Disks.from_json, (self._d.to_json_text(),))

    def __repr__(self) -> str:
        return f"<mdle.Disks {len(self)} disks>"


def sense(world: Union[Case, PathLike], pose: Sequence[float], reversing: bool = False) -> Dict[str, Any]:
    """The range sensors of the case's robot at a pose (paper section 3.1), as ``mdle sense``.

    :param world: a :class:`Case` (or a path to one).
    :param pose: (x, y, theta), theta in radians.
    :param reversing: the tail sensors are on (they count in ``ofd``).
    :returns: ``{"eye", "body", "tail"}`` float64 arrays of readings in ray order,
        ``"ofd"`` (rho, the least active reading) and ``"reversing"``.
    :raises InputError: for a pose outside the bounds or inside an obstacle.
    """
    if not isinstance(world, Case):
        world = load_case(world)
    x, y, theta = (float(v) for v in pose)
    return _mdle.sense(world._c, x, y, theta, bool(reversing))


class OptimiseResult:
    """The answer of :func:`optimise`: the fields of ``mdle optimise --json`` and the scaled program.

    Attributes: ``status`` (``optimal``, ``locally-optimal``, ``infeasible``,
    ``iteration-limit``, ``time-limit``, ``uncertified``), ``backend``, ``word``,
    ``alpha``, ``beta``, ``performance``, ``duration``, ``length``, ``final``,
    ``kkt_residual``, ``certificate`` ... (``fields``: the dict of all), and
    ``program``: the scaled :class:`Program`, or None without an answer.
    """

    def __init__(self, fields: Dict[str, Any], program: Optional[Program]) -> None:
        self.fields = fields
        self.program = program

    @property
    def ok(self) -> bool:
        """Whether the status is ``optimal`` or ``locally-optimal``."""
        return self.fields["status"] in ("optimal", "locally-optimal")

    def __getattr__(self, name: str) -> Any:
        fields = self.__dict__.get("fields")
        if fields is not None and name in fields:
            return fields[name]
        raise AttributeError(name)

    def __repr__(self) -> str:
        return f"<mdle.OptimiseResult {self.fields['status']}, Pi = {self.fields['performance']}>"


def optimise(program: Program, target: Sequence[float], disks: Optional[Disks] = None,
             backend: str = "ipopt", tolerance: float = 1e-6, search_words: int = 0, starts: int = 8,
             time_limit: float = 60.0) -> OptimiseResult:
    """Chooses the scalings (alpha, beta) of the plan's atoms minimising Pi = T + lambda |pi|.

    As ``mdle optimise PLAN --target x,y[,theta]``.

    :param target: (x, y) or (x, y, theta) to reach.
    :param disks: :class:`Disks` the trajectory must stay inside; the answer is
        then certified in them (else ``status`` is ``uncertified``).
    :param backend: ``ipopt``, ``nlopt`` (SLSQP) or ``nlopt-cobyla``.
    :param tolerance: on the target.
    :param search_words: optimise every admissible word up to this length and keep the best.
    :param starts: starts per word (the plan as written, then deterministic ones).
    :param time_limit: seconds for the whole search.
    :raises InputError: for a bad target or option.
    """
    fields, scaled = _mdle.optimise(program._p, [float(v) for v in target], float(tolerance),
                                    None if disks is None else disks._d, backend, int(search_words),
                                    int(starts), float(time_limit))
    return OptimiseResult(fields, None if scaled is None else Program(scaled))


class Certificate:
    """The verdict of :func:`verify` and its ``mdle-cert/2`` certificate.

    Attributes: ``verdict`` (``certified``, ``violated`` or ``unknown``),
    ``min_margin`` (m, least margin of the enclosures inside the disks),
    ``witness`` (for ``violated``: a dict with the atom, time, point proven
    outside every disk and its start; else None), ``unknown`` (where the proof
    did not go through, or None), ``report`` (the dict ``mdle verify --json``
    prints). :meth:`to_json` is the certificate; :meth:`save` writes it for
    ``mdle recheck``.
    """

    def __init__(self, verdict: str, min_margin: Optional[float], report: str, document: str) -> None:
        self._verdict = verdict
        self._min_margin = min_margin
        self._report = report  # JSON text of the report, parsed on demand
        self._document = document  # the mdle-cert/2 JSON text, parsed on demand

    @property
    def report(self) -> Dict[str, Any]:
        """The report ``mdle verify --json`` prints: verdict, min_margin, per-atom rows, witness / unknown."""
        if not isinstance(self._report, dict):
            self._report = _json.loads(self._report)
        return self._report

    @property
    def verdict(self) -> str:
        """``certified``, ``violated`` or ``unknown``."""
        return self._verdict

    @property
    def ok(self) -> bool:
        """Whether the verdict is ``certified``."""
        return self._verdict == "certified"

    @property
    def min_margin(self) -> Optional[float]:
        """The least margin (m) of every enclosure inside the disk union (None unless certified)."""
        m = self._min_margin
        return m if self.ok and m is not None and math.isfinite(m) else None

    @property
    def witness(self) -> Optional[Dict[str, Any]]:
        """For ``violated``: the atom, time and point proven outside every disk."""
        return self.report.get("witness")

    @property
    def unknown(self) -> Optional[Dict[str, Any]]:
        """For ``unknown``: where the proof did not go through."""
        return self.report.get("unknown")

    def __getstate__(self):
        return (self._verdict, self._min_margin, _json.dumps(self.report) if isinstance(self._report, dict)
                else self._report, self._document)

    def __setstate__(self, state):
        self._verdict, self._min_margin, self._report, self._document = state

    def to_json(self) -> Dict[str, Any]:
        """The ``mdle-cert/2`` document (a dict)."""
        return _json.loads(self._document)

    def save(self, path: PathLike) -> None:
        """Writes the ``mdle-cert/2`` certificate (``mdle recheck FILE`` re-checks it)."""
        with open(path, "w", encoding="utf-8") as f:
            _json.dump(self.to_json(), f, indent=1)
            f.write("\n")

    def __repr__(self) -> str:
        return f"<mdle.Certificate {self.verdict}, min margin {self.min_margin}>"


def verify(program: Program, disks: Disks, initial_box: Optional[Sequence[float]] = None,
           timing: str = "executed", disturbance: Optional[Mapping[str, float]] = None,
           sensor_error: Optional[float] = None, budget_ms: int = 10000,
           world: Optional[Case] = None) -> Certificate:
    """Proves the program's trajectories stay inside the union of disks (``certified``),
    shows a trajectory that leaves it (``violated``, with a witness), or says ``unknown``.

    As ``mdle verify PLAN --disks DISKS``. The proof is from validated
    enclosures and exact predicates, never from a floating-point run.

    :param program: the :class:`Program` to certify.
    :param disks: the :class:`Disks` of free space.
    :param initial_box: half widths around the start, one per state
        (unicycle dx, dy, dtheta); overrides the plan's ``uncertainty``.
    :param timing: ``executed`` (interrupts fire where their conditions hold
        along each trajectory) or ``any`` (sensor interrupts at any time).
    :param disturbance: control name -> bound: the applied control is
        sat(alpha U) + d(t), ``|d(t)| <= bound``.
    :param sensor_error: every reading may be off by up to this.
    :param budget_ms: wall-clock budget of the proof search, then ``unknown``.
    :param world: a :class:`Case` for the sensors, and to prove the disks free of its obstacles.
    :returns: a :class:`Certificate`.
    :raises InputError: for bad options (initial box of the wrong size, unknown control, ...).
    """
    verdict, min_margin, report, document = _mdle.verify(
        program._p, disks._d, None if initial_box is None else [float(v) for v in initial_box],
        timing, None if disturbance is None else {str(k): float(v) for k, v in disturbance.items()},
        None if sensor_error is None else float(sensor_error), int(budget_ms),
        None if world is None else world._c)
    return Certificate(verdict, min_margin, report, document)


class Recheck:
    """The result of :func:`recheck`: ``valid`` (a certified certificate whose every claim
    re-checked), ``claimed`` (its verdict), ``pieces_checked`` and ``failures``."""

    def __init__(self, d: Dict[str, Any]) -> None:
        self.valid: bool = d["valid"]
        self.claimed: str = d["claimed"]
        self.pieces_checked: int = d["pieces_checked"]
        self.failures: List[str] = list(d["failures"])

    def __bool__(self) -> bool:
        return self.valid

    def __repr__(self) -> str:
        return f"<mdle.Recheck valid={self.valid}, {self.pieces_checked} pieces>"


def recheck(path_or_dict: Union[PathLike, Mapping[str, Any], Certificate]) -> Recheck:
    """Re-checks an ``mdle-cert/2`` certificate from scratch, trusting only its plan,
    disks, initial set and timing (as ``mdle recheck``).

    :param path_or_dict: a path to a certificate file, its document, or a :class:`Certificate`.
    :raises InputError: if the document is malformed.
    """
    if isinstance(path_or_dict, Certificate):
        return Recheck(_mdle.recheck(path_or_dict._document, ""))
    if isinstance(path_or_dict, Mapping):
        return Recheck(_mdle.recheck(dict(path_or_dict), ""))
    return Recheck(_mdle.recheck_file(_os.fspath(path_or_dict)))
