#!/usr/bin/env python3
"""An independent reader of mdle's Flow* export (`mdle compile --to flowstar`).

It shares no code with the writer: it lexes the .model file by Flow*'s own
lexer rules (a number may start with '-', so `x -1` is two tokens and fails
to parse; `#` starts a comment to the end of the line), parses the
`hybrid reachability` grammar (settings in Flow*'s fixed order, modes with
`nonpoly ode` and `inv`, jumps with `guard`, `reset` and an aggregation,
one initial mode, `unsafe set`), checks that guards, invariants, resets and
the unsafe set are polynomial constraints `p <= c`, `p >= c`, `p = c` (a
number on the right), and simulates the model: RK4 while no jump is enabled
and the invariant holds, a jump as soon as its guard holds (the first in file
order; the crossing located by bisection).

It compares the end state and the switching times with `mdle exec --json` on
every bundled plan and on 50 random plans it writes itself, to 1e-6. A plan
whose interrupts read sensors exports with those literals dropped (the jumps
become free choices); there the reader follows exec's run instead (Model.
guided): each executed atom's mode for exec's duration, the invariant holding,
then enabled jumps to the next executed atom's mode.

usage: flowstar_reader.py MDLE CASES_DIR [--verbose]
"""
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile

TOL = 1e-6
WORST = [0.0]  # the largest difference seen on an agreeing comparison

# ----------------------------------------------------------------- lexer

# Flow*'s number: an optional '-', digits, a fraction, an exponent ('e+' only
# after a fraction).
NUMBER = re.compile(r"-?(?:\d*\.\d*e(?:\+\d+|-?\d+)|\d+e-?\d+|\d*\.\d*|\d+)")
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")
PUNCT = [":=", ">=", "<=", "'", "+", "*", "-", "=", ",", ";", ":", "(", ")", "{", "}", "[", "]", "^", "/", ">"]


class ParseError(Exception):
    pass


def lex(text):
    """Tokens (kind, value, line): kind NUM, ID or the punctuation itself."""
    tokens = []
    i, line, n = 0, 1, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
            continue
        if c in " \t\r":
            i += 1
            continue
        if c == "#":
            while i < n and text[i] != "\n":
                i += 1
            continue
        # Longest match, as flex does; on a tie the earlier rule (punctuation).
        best = None
        for p in PUNCT:
            if text.startswith(p, i):
                if best is None or len(p) > len(best[1]):
                    best = (p, p)
        m = NUMBER.match(text, i)
        if m and m.group(0) not in ("", "-", ".", "-.") and (best is None or len(m.group(0)) > len(best[1])):
            best = ("NUM", m.group(0))
        m = IDENT.match(text, i)
        if m and (best is None or len(m.group(0)) > len(best[1])):
            best = ("ID", m.group(0))
        if best is None:
            raise ParseError("line %d: unknown character %r" % (line, c))
        kind, val = best
        tokens.append((kind, float(val) if kind == "NUM" else val, line))
        i += len(val)
    return tokens


# ----------------------------------------------------------------- parser

FUNCS = {"sin", "cos", "exp", "log", "sqrt"}


class Parser:
    def __init__(self, tokens):
        self.t = tokens
        self.i = 0
        self.vars = []

    def peek(self, k=0):
        j = self.i + k
        return self.t[j] if j < len(self.t) else ("EOF", None, -1)

    def fail(self, what):
        tok = self.peek()
        raise ParseError("line %s: expected %s, found %r" % (tok[2], what, tok[1]))

    def take(self, kind, value=None):
        tok = self.peek()
        if tok[0] != kind or (value is not None and tok[1] != value):
            self.fail(value if value is not None else kind)
        self.i += 1
        return tok[1]

    def word(self, *words):
        for w in words:
            self.take("ID", w)

    def is_word(self, w, k=0):
        tok = self.peek(k)
        return tok[0] == "ID" and tok[1] == w

    def num(self):
        return self.take("NUM")

    def interval(self):
        """`in [lo, hi]`, returned as (lo, hi)."""
        self.word("in")
        self.take("[")
        lo = self.num()
        self.take(",")
        hi = self.num()
        self.take("]")
        return lo, hi

    def ident(self):
        return self.take("ID")

    # expressions: ('num', v) ('var', name) ('neg', e) ('+'|'-'|'*'|'/', a, b) ('^', a, n) ('call', f, e)
    def expr(self, poly):
        e = self.term(poly)
        while self.peek()[0] in ("+", "-"):
            op = self.take(self.peek()[0])
            e = (op, e, self.term(poly))
        return e

    def term(self, poly):
        e = self.unary(poly)
        while self.peek()[0] in ("*", "/"):
            op = self.take(self.peek()[0])
            if op == "/" and poly:
                self.fail("a polynomial (no division)")
            e = (op, e, self.unary(poly))
        return e

    def unary(self, poly):
        if self.peek()[0] == "-":
            self.take("-")
            return ("neg", self.unary(poly))
        return self.power(poly)

    def power(self, poly):
        e = self.atom(poly)
        if self.peek()[0] == "^":
            self.take("^")
            n = self.num()
            if n != int(n) or n < 0:
                self.fail("a non-negative integer exponent")
            e = ("^", e, int(n))
        return e

    def atom(self, poly):
        kind, val, _ = self.peek()
        if kind == "NUM":
            self.i += 1
            return ("num", val)
        if kind == "(":
            self.take("(")
            e = self.expr(poly)
            self.take(")")
            return e
        if kind == "ID" and val in FUNCS and self.peek(1)[0] == "(":
            if poly:
                self.fail("a polynomial (no %s)" % val)
            self.i += 1
            self.take("(")
            e = self.expr(poly)
            self.take(")")
            return ("call", val, e)
        if kind == "ID":
            if val not in self.vars:
                self.fail("a declared state variable, not %r" % val)
            self.i += 1
            return ("var", val)
        self.fail("an expression")

    def constraints(self):
        """p <= c, p >= c, p = c or p in [a, b], until '}'."""
        out = []
        while self.peek()[0] != "}":
            lhs = self.expr(True)
            if not uses_var(lhs):
                self.fail("a constraint on a variable (degree >= 1)")
            kind = self.peek()[0]
            if kind in ("<=", ">=", "="):
                self.take(kind)
                if self.peek()[0] != "NUM":
                    self.fail("a number on the right of the constraint")
                out.append((lhs, kind, self.num()))
            elif self.is_word("in"):
                lo, hi = self.interval()
                out.append((lhs, ">=", lo))
                out.append((lhs, "<=", hi))
            else:
                self.fail("<=, >=, = or in (Flow* has no strict comparison and no disjunction)")
        return out

    def model(self):
        m = {}
        self.word("hybrid", "reachability")
        self.take("{")
        self.word("state", "var")
        self.vars.append(self.ident())
        while self.peek()[0] == ",":
            self.take(",")
            self.vars.append(self.ident())
        m["vars"] = list(self.vars)
        # The settings, in Flow*'s fixed order.
        self.word("setting")
        self.take("{")
        s = {}
        self.word("fixed", "steps")
        s["step"] = self.num()
        self.word("time")
        s["time"] = self.num()
        self.word("remainder", "estimation")
        s["remainder"] = self.num()
        if self.is_word("identity"):
            self.word("identity", "precondition")
        else:
            self.word("QR", "precondition")
        self.word("gnuplot")
        if self.is_word("octagon"):
            self.word("octagon")
        else:
            self.word("interval")
        s["plot"] = (self.ident(), self.take(","), self.ident())
        if self.is_word("adaptive"):
            self.word("adaptive", "orders")
            self.take("{")
            self.word("min")
            lo = self.num()
            self.take(",")
            self.word("max")
            hi = self.num()
            self.take("}")
            s["orders"] = (lo, hi)
        else:
            self.word("fixed", "orders")
            n = self.num()
            s["orders"] = (n, n)
        self.word("cutoff")
        s["cutoff"] = self.num()
        self.word("precision")
        s["precision"] = self.num()
        self.word("output")
        s["output"] = self.ident()
        self.word("max", "jumps")
        s["max_jumps"] = self.num()
        self.word("print")
        if self.is_word("on"):
            self.word("on")
        else:
            self.word("off")
        self.take("}")
        m["settings"] = s
        # Modes.
        self.word("modes")
        self.take("{")
        modes = {}
        order = []
        while self.peek()[0] != "}":
            name = self.ident()
            if name in modes:
                self.fail("a new mode name, not %r again" % name)
            self.take("{")
            self.word("nonpoly", "ode")
            self.take("{")
            ode = {}
            while self.peek()[0] != "}":
                v = self.ident()
                if v not in self.vars or v in ode:
                    self.fail("a state variable without an ODE yet")
                self.take("'")
                self.take("=")
                ode[v] = self.expr(False)
            self.take("}")
            if set(ode) != set(self.vars):
                raise ParseError("mode %s: no ODE for %s" % (name, sorted(set(self.vars) - set(ode))))
            self.word("inv")
            self.take("{")
            inv = self.constraints()
            self.take("}")
            self.take("}")
            modes[name] = {"ode": ode, "inv": inv}
            order.append(name)
        self.take("}")
        m["modes"] = modes
        m["mode_order"] = order
        # Jumps.
        self.word("jumps")
        self.take("{")
        jumps = []
        while self.peek()[0] != "}":
            src = self.ident()
            self.take("-")
            self.take(">")
            dst = self.ident()
            for end in (src, dst):
                if end not in modes:
                    raise ParseError("jump %s -> %s: no mode %s" % (src, dst, end))
            self.word("guard")
            self.take("{")
            guard = self.constraints()
            self.take("}")
            self.word("reset")
            self.take("{")
            reset = {}
            while self.peek()[0] != "}":
                v = self.ident()
                if v not in self.vars:
                    self.fail("a state variable")
                self.take("'")
                self.take(":=")
                reset[v] = self.expr(True)
            self.take("}")
            if self.is_word("parallelotope"):
                self.word("parallelotope", "aggregation")
                self.take("{")
                while self.peek()[0] != "}":
                    self.i += 1
                self.take("}")
            else:
                self.word("interval", "aggregation")
            jumps.append({"from": src, "to": dst, "guard": guard, "reset": reset})
        self.take("}")
        m["jumps"] = jumps
        # The initial set: one mode.
        self.word("init")
        self.take("{")
        init_mode = self.ident()
        if init_mode not in modes:
            raise ParseError("init: no mode %s" % init_mode)
        self.take("{")
        box = {}
        while self.peek()[0] != "}":
            v = self.ident()
            box[v] = self.interval()
        self.take("}")
        if self.peek()[0] != "}":
            self.fail("'}' (Flow* has one initial mode)")
        self.take("}")
        self.take("}")
        if set(box) != set(self.vars):
            raise ParseError("init: no interval for %s" % sorted(set(self.vars) - set(box)))
        m["init"] = (init_mode, box)
        unsafe = {}
        if self.peek()[0] != "EOF":
            self.word("unsafe", "set")
            self.take("{")
            while self.peek()[0] != "}":
                name = self.ident()
                if name not in modes:
                    raise ParseError("unsafe set: no mode %s" % name)
                self.take("{")
                unsafe[name] = self.constraints()
                self.take("}")
            self.take("}")
        if self.peek()[0] != "EOF":
            self.fail("the end of the file")
        m["unsafe"] = unsafe
        return m


def uses_var(e):
    if e[0] == "var":
        return True
    if e[0] == "num":
        return False
    if e[0] in ("neg",):
        return uses_var(e[1])
    if e[0] == "call":
        return uses_var(e[2])
    if e[0] == "^":
        return uses_var(e[1])
    return uses_var(e[1]) or uses_var(e[2])


def to_python(e, index):
    k = e[0]
    if k == "num":
        return repr(e[1])
    if k == "var":
        return "v[%d]" % index[e[1]]
    if k == "neg":
        return "(-%s)" % to_python(e[1], index)
    if k == "call":
        return "math.%s(%s)" % (e[1], to_python(e[2], index))
    if k == "^":
        return "(%s ** %d)" % (to_python(e[1], index), e[2])
    return "(%s %s %s)" % (to_python(e[1], index), k, to_python(e[2], index))


def compile_fn(src):
    return eval("lambda v: " + src, {"math": math})


# ----------------------------------------------------------------- simulation

class Model:
    def __init__(self, m):
        self.m = m
        self.vars = m["vars"]
        self.index = {v: i for i, v in enumerate(self.vars)}
        self.ode = {}
        self.rate_one = {}
        for name, mode in m["modes"].items():
            src = "[" + ", ".join(to_python(mode["ode"][v], self.index) for v in self.vars) + "]"
            self.ode[name] = compile_fn(src)
            self.rate_one[name] = {v for v in self.vars if mode["ode"][v] == ("num", 1.0)}
        self.inv = {n: self.constraints(md["inv"]) for n, md in m["modes"].items()}
        self.jumps = {n: [] for n in m["modes"]}
        for j in m["jumps"]:
            reset = [(self.index[v], compile_fn(to_python(e, self.index))) for v, e in j["reset"].items()]
            self.jumps[j["from"]].append((j, self.constraints(j["guard"]), reset))

    def constraints(self, cs):
        out = []
        for lhs, op, c in cs:
            var = lhs[1] if lhs[0] == "var" else None
            out.append((compile_fn(to_python(lhs, self.index)), op, c, var))
        return out

    @staticmethod
    def margin(cs, v):
        """min over the constraints of their slack (>= 0 where all hold)."""
        m = math.inf
        for f, op, c, _ in cs:
            x = f(v)
            s = c - x if op == "<=" else x - c if op == ">=" else -abs(x - c)
            m = min(m, s)
        return m

    def rk4(self, mode, v, h):
        f = self.ode[mode]
        k1 = f(v)
        k2 = f([a + 0.5 * h * b for a, b in zip(v, k1)])
        k3 = f([a + 0.5 * h * b for a, b in zip(v, k2)])
        k4 = f([a + h * b for a, b in zip(v, k3)])
        return [a + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(v, k1, k2, k3, k4)]

    def first_enabled(self, mode, v, tol):
        for j, guard, reset in self.jumps[mode]:
            if self.margin(guard, v) >= -tol:
                return j, reset
        return None

    def event(self, mode, v):
        for _, guard, _ in self.jumps[mode]:
            if self.margin(guard, v) >= 0:
                return True
        return self.margin(self.inv[mode], v) < 0

    def simulate(self, h=1e-3, jump_tol=1e-9):
        mode, box = self.m["init"]
        v = [0.5 * (box[x][0] + box[x][1]) for x in self.vars]
        horizon = self.m["settings"]["time"]
        max_jumps = self.m["settings"]["max_jumps"]
        t, jumps, visits = 0.0, 0, []
        enter = 0.0
        while True:
            taken = self.first_enabled(mode, v, jump_tol)
            if taken is not None:
                j, reset = taken
                jumps += 1
                if jumps > max_jumps:
                    raise RuntimeError("more than max jumps %d" % max_jumps)
                visits.append((mode, enter, t))
                nv = list(v)
                for i, f in reset:
                    nv[i] = f(v)
                v, mode, enter = nv, j["to"], t
                continue
            if not self.jumps[mode] or t >= horizon - 1e-12:
                visits.append((mode, enter, t))
                return {"mode": mode, "state": dict(zip(self.vars, v)), "time": t, "visits": visits,
                        "jumps": jumps}
            if self.margin(self.inv[mode], v) < -jump_tol:
                raise RuntimeError("mode %s entered outside its invariant" % mode)
            # A step, landing exactly on clock bounds (c' = 1 against a number).
            step = min(h, horizon - t)
            for (f, op, c, var) in self.inv[mode] + [x for _, g, _ in self.jumps[mode] for x in g]:
                if var in self.rate_one[mode]:
                    gap = c - v[self.index[var]]
                    if 0 < gap < step:
                        step = gap
            nv = self.rk4(mode, v, step)
            if self.event(mode, nv):
                lo, hi = 0.0, step
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    if mid <= lo or mid >= hi:
                        break
                    if self.event(mode, self.rk4(mode, v, mid)):
                        hi = mid
                    else:
                        lo = mid
                step = hi
                nv = self.rk4(mode, v, hi)
                if self.first_enabled(mode, nv, jump_tol) is None:
                    raise RuntimeError("mode %s: the invariant ends with no jump enabled (t = %g)" % (mode, t + hi))
            v, t = nv, t + step


    # ------------------------------------------------------------ guided runs
    #
    # A plan whose interrupts read sensors compiles with those literals
    # dropped (an over-approximation: the jumps may then fire whenever their
    # other literals hold). Such an automaton has many runs; the check is that
    # mdle exec's run is one of them: the reader dwells in the mode of each
    # executed atom for exactly its executed duration (the invariant holding
    # all along), then follows enabled jumps, through zero-dwell entry modes
    # only, to the mode of the next executed atom (or to the final mode).

    def is_entry(self, mode):
        return any(var in self.rate_one[mode] and op == "<=" and c <= 0
                   for _, op, c, var in self.inv[mode])

    def paths_to(self, mode, v, want, tol, depth=0):
        """Every chain of enabled jumps from mode, through entry modes, to a
        mode satisfying want(mode): yields (mode, state)."""
        if depth > 2 * len(self.m["modes"]):
            return
        for j, guard, reset in self.jumps[mode]:
            if self.margin(guard, v) < -tol:
                continue
            nv = list(v)
            for i, f in reset:
                nv[i] = f(v)
            to = j["to"]
            if want(to):
                yield to, nv
            elif self.is_entry(to):
                yield from self.paths_to(to, nv, want, tol, depth + 1)

    def guided(self, executed, sensors, h=1e-3, tol=1e-6):
        mode, box = self.m["init"]
        v = []
        for x in self.vars:
            # a sensor no world answers reads +inf: the top of its box
            v.append(box[x][1] if x in sensors else 0.5 * (box[x][0] + box[x][1]))
        failure = ["no run"]

        def want_for(e):
            if e is None:
                return lambda m: not self.jumps[m]
            tag = re.compile(r"^m\d+_b%d_\d+_%s$" % (e["behaviour"], re.escape(e["atom"])))
            return lambda m: bool(self.jumps[m]) and not self.is_entry(m) and tag.match(m) is not None

        def dwell(mode, v, t, e):
            if self.margin(self.inv[mode], v) < -tol:
                return None, "mode %s entered outside its invariant" % mode
            end = t + e["duration"]
            while t < end - 1e-12:
                step = min(h, end - t)
                v, t = self.rk4(mode, v, step), t + step
                if self.margin(self.inv[mode], v) < -tol:
                    return None, ("mode %s: the invariant fails at t = %.9g, before exec's switch at %.9g"
                                  % (mode, t, end))
            return v, None

        def search(k, mode, v, t, visits):
            e = executed[k] if k < len(executed) else None
            want = want_for(e)
            options = [(mode, v)] if want(mode) else list(self.paths_to(mode, v, want, tol))
            if not options:
                failure[0] = "t = %.9g: no enabled jumps from %s lead to the mode of %s" % (
                    t, mode, "the end" if e is None else "atom %s of behaviour %d" % (e["atom"], e["behaviour"]))
            for m2, v2 in options:
                if e is None:
                    return {"mode": m2, "state": dict(zip(self.vars, v2)), "time": t, "visits": visits,
                            "jumps": len(visits)}
                v3, why = dwell(m2, v2, t, e)
                if v3 is None:
                    failure[0] = why
                    continue
                t3 = t + e["duration"]
                found = search(k + 1, m2, v3, t3, visits + [(m2, t, t3)])
                if found is not None:
                    return found
            return None

        found = search(0, mode, v, 0.0, [])
        if found is None:
            raise RuntimeError(failure[0])
        return found


def read_model(text):
    p = Parser(lex(text))
    return p.model()


# ----------------------------------------------------------------- the checks

def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), r.returncode, r.stderr.strip()))
    return r.stdout


def sensors_read(plan_text):
    """The sensors a plan reads (outside comments)."""
    code = "\n".join(line.split("#", 1)[0] for line in plan_text.splitlines())
    return set(re.findall(r"\b(eye|body|tail|ofd)\b", code))


def check_plan(mdle, path, tmp, verbose):
    """Returns a list of problems (empty: agreed)."""
    out = os.path.join(tmp, os.path.basename(path) + ".model")
    run([mdle, "compile", path, "--to", "flowstar", "-o", out])
    with open(out) as f:
        text = f.read()
    model = Model(read_model(text))
    ex = json.loads(run([mdle, "exec", path, "--json"]))
    with open(path) as f:
        sensors = sensors_read(f.read())
    sim = model.guided(ex["executed"], sensors) if sensors else model.simulate()
    problems = []
    if model.jumps[sim["mode"]]:
        problems.append("the run ended in %s, which has jumps (horizon %g reached?)" % (sim["mode"], sim["time"]))
    for name, value in ex["final"].items():
        got = sim["state"].get(name)
        if got is not None:
            WORST[0] = max(WORST[0], abs(got - value))
        if got is None or abs(got - value) > TOL:
            problems.append("final %s: flowstar %r, exec %r" % (name, got, value))
    if abs(sim["time"] - ex["duration"]) > TOL:
        problems.append("duration: flowstar %r, exec %r" % (sim["time"], ex["duration"]))
    dwells = [(m, t1 - t0, t1) for m, t0, t1 in sim["visits"] if t1 - t0 > 1e-9 and model.jumps[m]]
    executed = ex["executed"]
    if len(dwells) != len(executed):
        problems.append("%d timed modes, %d executed atoms: %s vs %s" % (
            len(dwells), len(executed), [d[0] for d in dwells], [e["atom"] for e in executed]))
    else:
        switch = 0.0
        for (m, d, t1), e in zip(dwells, executed):
            switch += e["duration"]
            if not m.endswith("_" + e["atom"]):
                problems.append("mode %s for atom %s" % (m, e["atom"]))
            WORST[0] = max(WORST[0], abs(d - e["duration"]), abs(t1 - switch))
            if abs(d - e["duration"]) > TOL or abs(t1 - switch) > TOL:
                problems.append("%s: dwell %r ending %r, exec %r ending %r" % (m, d, t1, e["duration"], switch))
    if verbose:
        print("  %s: %d modes, %d jumps, t = %.9g, %s" % (
            os.path.basename(path), len(model.m["modes"]), sim["jumps"], sim["time"],
            ", ".join("%s = %.9g" % kv for kv in sorted(sim["state"].items()) if kv[0] in ex["final"])))
    return problems


# random plans -------------------------------------------------------------

def rnd(r, lo, hi, digits=2):
    return round(r.uniform(lo, hi), digits)


def condition(r, model):
    states = ["x", "y", "theta"] + (["phi"] if model == "car" else [])
    def lit():
        s = r.choice(states + ["t"])
        op = r.choice([">", ">=", "<", "<="])
        c = rnd(r, 0.2, 2.0) if s == "t" else rnd(r, -1.5, 1.5)
        if s == "t":
            op = r.choice([">", ">="])
        return "%s %s %s" % (s, op, c)
    k = r.random()
    if k < 0.6:
        return lit()
    if k < 0.8:
        return "%s || %s" % (lit(), lit())
    return "%s && %s" % (lit(), lit())


def random_plan(seed):
    r = random.Random(seed)
    model = r.choice(["unicycle", "car"])
    lines = ["# random plan %d for the flowstar reader" % seed]
    if model == "unicycle":
        lines.append("model unicycle")
        lines.append("start (x = %s, y = %s, theta = %s)" % (rnd(r, -1, 1), rnd(r, -1, 1), rnd(r, -1, 1)))
    else:
        lines.append("model car(wheelbase = 0.5)")
        lines.append("start (x = %s, y = %s, theta = %s, phi = 0)" % (rnd(r, -1, 1), rnd(r, -1, 1), rnd(r, -1, 1)))
    lines.append("lambda 0.1")
    if r.random() < 0.4:
        lines.append("u_max (v = 1, omega = 1.5)" if model == "unicycle" else "u_max (v = 1, steer = 2)")
    names = []
    for k in range(r.randint(2, 4)):
        name = "a%d" % k
        names.append(name)
        if model == "unicycle":
            v = r.choice([str(rnd(r, -1, 1.5)), "1 - 0.2 * x", "0.5 + 0.3 * cos(theta)", "0.2 + 0.5 * t"])
            w = r.choice([str(rnd(r, -1.5, 1.5)), "-2 * (theta - %s)" % rnd(r, -1, 1), "0.4 * y", "0.5 * sin(t)"])
            u = "(v = %s, omega = %s)" % (v, w)
        else:
            v = r.choice([str(rnd(r, -1, 1)), "0.8 - 0.1 * x", "0.5 + 0.2 * t"])
            # Feedback on phi keeps it away from +-pi/2 (where tan(phi) blows up).
            s = r.choice(["2 * (%s - phi)" % rnd(r, -0.5, 0.5), "-phi", "0.3 * sin(t) - phi"])
            u = "(v = %s, steer = %s)" % (v, s)
        until = " until %s" % condition(r, model) if r.random() < 0.6 else ""
        lines.append("atom %s u = %s%s for %s" % (name, u, until, rnd(r, 0.3, 2.0)))

    def item():
        a = r.choice(names)
        if r.random() < 0.3:
            a += "(alpha = %s, beta = %s)" % (rnd(r, 0.5, 1.5), rnd(r, 0.5, 1.5))
        return a

    behaviours = []
    for k in range(r.randint(0, 2)):
        head = "behaviour b%d" % k
        if r.random() < 0.5:
            head += " until %s" % condition(r, model)
        if r.random() < 0.5:
            head += " for %s" % rnd(r, 0.5, 3.0)
        lines.append(head + " {")
        for _ in range(r.randint(1, 3)):
            lines.append("  " + item())
        lines.append("}")
        behaviours.append("b%d" % k)
    head = "plan"
    if r.random() < 0.3:
        head += " until %s" % condition(r, model).replace("t ", "t ")
    if r.random() < 0.3:
        head += " for %s" % rnd(r, 1.0, 6.0)
    lines.append(head + " {")
    unused = list(behaviours)
    for _ in range(r.randint(1, 4) + len(behaviours)):
        k = r.random()
        if k < 0.5 or not behaviours:
            if k < 0.2:
                inline = " ".join(item() for _ in range(r.randint(1, 2)))
                tail = ""
                if r.random() < 0.5:
                    tail += " until %s" % condition(r, model)
                if r.random() < 0.5:
                    tail += " for %s" % rnd(r, 0.5, 2.5)
                lines.append("  { %s }%s" % (inline, tail))
            else:
                lines.append("  " + item())
        else:
            lines.append("  " + (unused.pop() if unused else r.choice(behaviours)))
    lines += ["  " + b for b in unused]
    lines.append("}")
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    mdle, cases = argv[1], argv[2]
    verbose = "--verbose" in argv
    failures, agreed, total = [], 0, 0
    with tempfile.TemporaryDirectory(prefix="mdle_flowstar_") as tmp:
        plans = []
        plan_dir = os.path.join(cases, "plans")
        for name in sorted(os.listdir(plan_dir)):
            if not name.endswith(".mdle"):
                continue
            path = os.path.join(plan_dir, name)
            plans.append(path)
        bundled = len(plans)
        for seed in range(50):
            path = os.path.join(tmp, "random_%02d.mdle" % seed)
            with open(path, "w") as f:
                f.write(random_plan(seed))
            plans.append(path)
        for k, path in enumerate(plans):
            total += 1
            try:
                problems = check_plan(mdle, path, tmp, verbose)
            except (ParseError, RuntimeError) as e:
                problems = [str(e)]
            if problems:
                failures.append((path, problems))
                if k >= bundled:
                    with open(path) as f:
                        problems.append("plan:\n" + f.read())
            else:
                agreed += 1
        print("flowstar reader: %d of %d plans agree with mdle exec to %g (%d bundled, %d random); "
              "largest difference %.3g" % (agreed, total, TOL, bundled, total - bundled, WORST[0]))
        for path, problems in failures:
            print("FAIL %s" % os.path.basename(path))
            for p in problems:
                print("  " + p)
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
