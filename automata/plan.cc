#include "automata/plan.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace mdle::automata {

PlanSlots::PlanSlots(const Model& model) {
  const auto& names = model.state_names();
  num_states = static_cast<int>(names.size());
  t = 0;
  state = 1;
  eye = state + num_states;
  body = eye + 1;
  tail = eye + 2;
  ofd = eye + 3;
  size = eye + 4;
  std::vector<std::string> all;
  all.reserve(size);
  all.push_back("t");
  for (const auto& n : names) all.push_back(n);
  for (const char* s : {"eye", "body", "tail", "ofd"}) all.push_back(s);
  table = VariableTable(std::move(all));
}

namespace {

// An expression split as coefficient * core, the core printed canonically
// (prefix form): "2 * v" and "v / 0.5" both give (2, "v").
struct Factored {
  double coef = 1.0;
  std::string core;  // "1" for a pure constant
};

std::string Prefix(const Expression& e, int i);

Factored Factor(const Expression& e, int i) {
  const auto& n = e.nodes()[i];
  switch (n.op) {
    case Op::kConstant: return {n.value, "1"};
    case Op::kNeg: {
      Factored f = Factor(e, n.a);
      f.coef = -f.coef;
      return f;
    }
    case Op::kMul: {
      const Factored a = Factor(e, n.a), b = Factor(e, n.b);
      std::string core = a.core == "1" ? b.core : b.core == "1" ? a.core : "*(" + a.core + "," + b.core + ")";
      return {a.coef * b.coef, core};
    }
    case Op::kDiv: {
      const Factored a = Factor(e, n.a), b = Factor(e, n.b);
      if (b.coef == 0.0) return {1.0, Prefix(e, i)};
      std::string core = b.core == "1" ? a.core : "/(" + a.core + "," + b.core + ")";
      return {a.coef / b.coef, core};
    }
    default: return {1.0, Prefix(e, i)};
  }
}

std::string Prefix(const Expression& e, int i) {
  const auto& n = e.nodes()[i];
  switch (n.op) {
    case Op::kConstant: return FormatNumber(n.value);
    case Op::kVariable: return e.variables().name(n.slot);
    default: break;
  }
  std::string out = to_string(n.op);
  out += '(';
  if (n.a >= 0) out += Prefix(e, n.a);
  if (n.b >= 0) out += "," + Prefix(e, n.b);
  out += ')';
  return out;
}

Factored Factor(const Expression& e) {
  if (e.nodes().empty()) return {0.0, "1"};
  return Factor(e, e.root());
}

bool SameInterrupt(const Atom& a, const Atom& b) {
  if (a.interrupt.has_value() != b.interrupt.has_value()) return false;
  return !a.interrupt || a.interrupt->ToString() == b.interrupt->ToString();
}

// Symbolic test: every control factors as c_i * core_i with equal cores and
// one common ratio c_b,i / c_a,i. The ratios are doubles of the constants as
// written: they count as equal within 4 units in the last place, so 0.3 / 0.1
// and 3 / 1 agree (decimal constants are not exact doubles) while 1 and
// 1.0000000000001 do not. Returns the ratio, or nullopt when that is not shown.
std::optional<double> SymbolicRatio(const Atom& a, const Atom& b) {
  std::optional<double> ratio;
  for (std::size_t i = 0; i < a.u.size(); ++i) {
    const Factored fa = Factor(a.u[i]), fb = Factor(b.u[i]);
    if (fa.coef == 0.0 && fb.coef == 0.0) continue;  // both identically zero
    if (fa.coef == 0.0 || fb.coef == 0.0 || fa.core != fb.core) return std::nullopt;
    const double r = fb.coef / fa.coef;
    if (!std::isfinite(r) || r == 0.0) return std::nullopt;
    if (ratio && !(std::abs(*ratio - r) <= 4 * std::numeric_limits<double>::epsilon() * std::abs(r)))
      return std::nullopt;
    ratio = r;
  }
  return ratio;
}

// (alpha, beta) with b = (alpha, beta) a, or nullopt.
std::optional<std::pair<double, double>> ScalingFactor(const Atom& a, const Atom& b) {
  if (a.signal || b.signal) return std::nullopt;  // a recorded signal is its own atom
  if (a.u.size() != b.u.size() || !SameInterrupt(a, b)) return std::nullopt;
  if (!(a.T > 0) || !(b.T > 0)) return std::nullopt;
  // Decided on the expressions only: what the symbolic test cannot show to
  // be a scaling is not one (the alphabet accepts it).
  const std::optional<double> alpha = SymbolicRatio(a, b);
  if (!alpha || *alpha == 0.0) return std::nullopt;
  return std::make_pair(*alpha, b.T / a.T);
}

}  // namespace

bool IsScalingOf(const Atom& a, const Atom& b) { return ScalingFactor(a, b).has_value(); }

namespace internal {
/// (alpha, beta) with b = (alpha, beta) a, for the executor's retrace.
std::optional<std::pair<double, double>> AtomScalingFactor(const Atom& a, const Atom& b) {
  return ScalingFactor(a, b);
}
}  // namespace internal

int Alphabet::Add(Atom atom) {
  MDLE_THROW_UNLESS(!atom.name.empty(), atom.where, "an atom needs a name");
  MDLE_THROW_UNLESS(Find(atom.name) < 0, atom.where,
                    "atom '" + atom.name + "' is defined twice");
  MDLE_THROW_UNLESS(std::isfinite(atom.T) && atom.T > 0, atom.where.Field("T"),
                    "atom '" + atom.name + "': the timer T must be positive and finite, got " +
                        FormatNumber(atom.T));
  for (const Atom& other : atoms_) {
    if (const auto f = ScalingFactor(other, atom)) {
      throw InputError(atom.where,
                       "atom '" + atom.name + "' is a scaling (alpha = " + FormatNumber(f->first) +
                           ", beta = " + FormatNumber(f->second) + ") of atom '" + other.name +
                           "'; an alphabet holds no scalings: write (alpha, beta) on '" +
                           other.name + "' instead");
    }
  }
  atoms_.push_back(std::move(atom));
  return static_cast<int>(atoms_.size()) - 1;
}

int Alphabet::Find(const std::string& name) const {
  for (std::size_t i = 0; i < atoms_.size(); ++i)
    if (atoms_[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

// Every variable the expression reads names the same slot in the plan's table.
bool ReadsPlanSlots(const Expression& e, const PlanSlots& slots) {
  for (const auto& n : e.nodes()) {
    if (n.op != Op::kVariable) continue;
    if (n.slot < 0 || n.slot >= slots.size) return false;
    if (e.variables().name(n.slot) != slots.table.name(n.slot)) return false;
  }
  return true;
}

void ValidateCondition(const std::optional<Expression>& e, const PlanSlots& slots,
                       const SourceLocation& where, const std::string& what) {
  if (!e) return;
  MDLE_THROW_UNLESS(ReadsPlanSlots(*e, slots), where,
                    what + ": the interrupt reads variables the model does not have");
}

void ValidateItems(const Program& p, const PlanSlots& slots, const std::vector<BehaviourItem>& items,
                   const SourceLocation& where, int depth) {
  MDLE_THROW_UNLESS(depth < 1000, where, "behaviours nested deeper than 1000");
  MDLE_THROW_UNLESS(!items.empty(), where, "an empty behaviour");
  for (std::size_t k = 0; k < items.size(); ++k) {
    const BehaviourItem& item = items[k];
    if (item.is_atom()) {
      const ScaledAtom& s = item.atom;
      const SourceLocation at = s.where.file.empty() && s.where.field.empty() && s.where.line == 0
                                    ? where.Field("[" + std::to_string(k) + "]")
                                    : s.where;
      MDLE_THROW_UNLESS(s.atom >= 0 && s.atom < p.alphabet.size(), at,
                        "unknown atom (index " + std::to_string(s.atom) + ")");
      const std::string name = "atom '" + p.alphabet[s.atom].name + "'";
      MDLE_THROW_UNLESS(std::isfinite(s.alpha), at.Field("alpha"), name + ": alpha must be finite");
      MDLE_THROW_UNLESS(std::isfinite(s.beta) && s.beta > 0, at.Field("beta"),
                        name + ": beta must be positive and finite, got " + FormatNumber(s.beta));
      MDLE_THROW_UNLESS(std::isfinite(s.beta * p.alphabet[s.atom].T), at.Field("beta"),
                        name + ": beta T overflows");
    } else {
      const Behaviour& b = *item.behaviour;
      const SourceLocation at = b.where.file.empty() && b.where.field.empty() && b.where.line == 0
                                    ? where.Field("[" + std::to_string(k) + "]")
                                    : b.where;
      if (b.T) {
        MDLE_THROW_UNLESS(std::isfinite(*b.T) && *b.T > 0, at.Field("T"),
                          "a behaviour's timer T must be positive and finite, got " + FormatNumber(*b.T));
      }
      ValidateCondition(b.interrupt, slots, at.Field("interrupt"), "behaviour");
      ValidateItems(p, slots, b.items, at.Field("items"), depth + 1);
    }
  }
}

}  // namespace

void Validate(const Program& program) {
  const SourceLocation file{program.file, 0, 0, ""};
  MDLE_THROW_UNLESS(program.model != nullptr, file.Field("model"), "no model");
  const Model& model = *program.model;
  const int n = model.num_states(), m = model.num_controls();
  MDLE_THROW_UNLESS(static_cast<int>(program.start.size()) == n, file.Field("start"),
                    "the start state has " + std::to_string(program.start.size()) +
                        " entries; model " + model.name() + " has " + std::to_string(n) + " states");
  for (int i = 0; i < n; ++i)
    MDLE_THROW_UNLESS(std::isfinite(program.start[i]), file.Field("start").Field("[" + std::to_string(i) + "]"),
                      "start " + model.state_names()[i] + " must be a finite number");
  if (const auto* d = dynamic_cast<const DeclaredModel*>(&model)) d->CheckStart(program.start);
  MDLE_THROW_UNLESS(std::isfinite(program.lambda) && program.lambda >= 0, file.Field("lambda"),
                    "lambda must be a finite number >= 0, got " + FormatNumber(program.lambda));
  if (!program.u_max.empty()) {
    MDLE_THROW_UNLESS(static_cast<int>(program.u_max.size()) == m, file.Field("u_max"),
                      "u_max has " + std::to_string(program.u_max.size()) + " entries; model " +
                          model.name() + " has " + std::to_string(m) + " controls");
    for (int j = 0; j < m; ++j)
      MDLE_THROW_UNLESS(!std::isnan(program.u_max[j]) && program.u_max[j] > 0,
                        file.Field("u_max").Field("[" + std::to_string(j) + "]"),
                        "u_max entries must be positive");
  }
  const PlanSlots slots(model);
  MDLE_THROW_UNLESS(!program.alphabet.empty(), file.Field("alphabet"), "an empty alphabet");
  for (const Atom& a : program.alphabet.atoms()) {
    MDLE_THROW_UNLESS(static_cast<int>(a.u.size()) == m, a.where.Field("u"),
                      "atom '" + a.name + "' has " + std::to_string(a.u.size()) +
                          " controls; model " + model.name() + " has " + std::to_string(m));
    for (const auto& e : a.u)
      MDLE_THROW_UNLESS(ReadsPlanSlots(e, slots), a.where.Field("u"),
                        "atom '" + a.name + "': a control reads variables the model does not have");
    MDLE_THROW_UNLESS(std::isfinite(a.T) && a.T > 0, a.where.Field("T"),
                      "atom '" + a.name + "': the timer T must be positive and finite");
    ValidateCondition(a.interrupt, slots, a.where.Field("interrupt"), "atom '" + a.name + "'");
  }
  MDLE_THROW_UNLESS(!program.plan.behaviours.empty(), file.Field("plan"), "an empty plan");
  if (program.plan.T)
    MDLE_THROW_UNLESS(std::isfinite(*program.plan.T) && *program.plan.T > 0, file.Field("plan").Field("T"),
                      "the plan's timer T must be positive and finite");
  ValidateCondition(program.plan.interrupt, slots, file.Field("plan").Field("interrupt"), "plan");
  for (std::size_t i = 0; i < program.plan.behaviours.size(); ++i) {
    const Behaviour& b = program.plan.behaviours[i];
    const SourceLocation at = b.where.file.empty() && b.where.field.empty() && b.where.line == 0
                                  ? file.Field("plan").Field("[" + std::to_string(i) + "]")
                                  : b.where;
    if (b.T)
      MDLE_THROW_UNLESS(std::isfinite(*b.T) && *b.T > 0, at.Field("T"),
                        "a behaviour's timer T must be positive and finite, got " + FormatNumber(*b.T));
    ValidateCondition(b.interrupt, slots, at.Field("interrupt"), "behaviour");
    ValidateItems(program, slots, b.items, at, 1);
  }
}

namespace {
int CountItems(const std::vector<BehaviourItem>& items) {
  int n = 0;
  for (const auto& item : items) n += item.is_atom() ? 1 : CountItems(item.behaviour->items);
  return n;
}
}  // namespace

int CountAtoms(const Plan& plan) {
  int n = 0;
  for (const auto& b : plan.behaviours) n += CountItems(b.items);
  return n;
}

}  // namespace mdle::automata
