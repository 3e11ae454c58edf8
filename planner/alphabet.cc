#include "planner/alphabet.h"

#include <cmath>
#include <sstream>

#include "automata/error.h"
#include "planner/steer.h"

namespace mdle::planner {

const char* to_string(AtomRole r) {
  switch (r) {
    case AtomRole::kTurn: return "turn";
    case AtomRole::kStraight: return "straight";
    case AtomRole::kArc: return "arc";
    case AtomRole::kSteer: return "steer";
    case AtomRole::kFeedback: return "feedback";
    case AtomRole::kOther: return "other";
  }
  return "other";
}

namespace {

std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

automata::Atom ConstantAtom(const automata::Model& model, const std::string& name,
                            std::vector<double> u, double T) {
  automata::Atom a;
  a.name = name;
  for (double v : u) a.u.push_back(automata::Expression::Constant(v));
  (void)model;
  a.T = T;
  return a;
}

}  // namespace

automata::Program BuiltinAlphabet(const geometry::Robot& robot, double lambda) {
  automata::Program p;
  if (robot.model == "car") {
    p.model = automata::MakeModel("car", {{"wheelbase", robot.wheelbase}});
    p.alphabet.Add(ConstantAtom(*p.model, "steer", {0.0, 1.0}, 1.0));
    p.alphabet.Add(ConstantAtom(*p.model, "drive", {1.0, 0.0}, 1.0));
    p.start = {0.0, 0.0, 0.0, 0.0};
  } else {
    p.model = automata::MakeModel("unicycle", {});
    p.alphabet.Add(ConstantAtom(*p.model, "turn", {0.0, 1.0}, 1.0));
    p.alphabet.Add(ConstantAtom(*p.model, "straight", {1.0, 0.0}, 1.0));
    p.alphabet.Add(ConstantAtom(*p.model, "arc_left", {1.0, 1.0}, 1.0));
    p.alphabet.Add(ConstantAtom(*p.model, "arc_right", {1.0, -1.0}, 1.0));
    p.start = {0.0, 0.0, 0.0};
  }
  p.lambda = lambda;
  return p;
}

PlannerAlphabet::PlannerAlphabet(automata::Program program, const geometry::Robot& robot,
                                 const SourceLocation& where)
    : program_(std::move(program)) {
  MDLE_THROW_UNLESS(program_.model != nullptr, where, "the alphabet has no model");
  MDLE_THROW_UNLESS(program_.model->name() == robot.model, where,
                    "the alphabet is for model '" + program_.model->name() +
                        "' but the robot is a '" + robot.model + "'");
  is_car_ = robot.model == "car";
  limits_.v_max = robot.v_max;
  limits_.omega_max = robot.omega_max;
  limits_.steer_max = robot.steer_max;
  limits_.wheelbase = robot.wheelbase;
  if (!program_.u_max.empty()) {
    limits_.v_max = std::min(limits_.v_max, program_.u_max[0]);
    if (is_car_) {
      limits_.steer_rate_max = program_.u_max[1];
    } else {
      limits_.omega_max = std::min(limits_.omega_max, program_.u_max[1]);
    }
  }

  for (int i = 0; i < program_.alphabet.size(); ++i) {
    const automata::Atom& a = program_.alphabet[i];
    RoleAtom r;
    r.index = i;
    r.T = a.T;
    bool constant = a.u.size() == 2;
    for (const auto& e : a.u) constant = constant && e.IsConstant();
    if (!constant) {
      r.role = AtomRole::kFeedback;
      atoms_.push_back(r);
      continue;
    }
    const std::vector<double> none;
    for (const auto& e : a.u) r.u0.push_back(e.Evaluate<double>(none));
    const double v = r.u0[0], w = r.u0[1];
    if (v == 0.0 && w != 0.0) {
      r.role = is_car_ ? AtomRole::kSteer : AtomRole::kTurn;
    } else if (v != 0.0 && w == 0.0) {
      r.role = AtomRole::kStraight;
    } else if (v != 0.0 && !is_car_) {
      r.role = AtomRole::kArc;
      r.curvature = w / v;
    }
    atoms_.push_back(r);
  }

  // The alphabet must move the model: closed forms reach points ahead and to
  // both sides in an open disk.
  const ClosedFormSteerer steer;
  const double reach = 1.0;
  for (double bearing : {0.0, 0.7, -0.7}) {
    SteerRequest q;
    q.state.assign(program_.model->num_states(), 0.0);
    q.target = Point(reach * std::cos(bearing), reach * std::sin(bearing));
    q.disk = geometry::Disk{Point::Zero(), 10.0};
    q.speed = limits_.v_max;
    q.lambda = program_.lambda;
    MDLE_THROW_UNLESS(steer.Steer(*this, q).has_value(), where,
                      "the alphabet cannot move the model: no behaviour of its atoms reaches a "
                      "point at bearing " + Num(bearing) + " rad (needs atoms that translate "
                      "and turn)");
  }
}

std::vector<const RoleAtom*> PlannerAlphabet::WithRole(AtomRole role) const {
  std::vector<const RoleAtom*> out;
  for (const auto& a : atoms_)
    if (a.role == role) out.push_back(&a);
  return out;
}

}  // namespace mdle::planner
