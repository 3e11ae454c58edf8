// The steerer backends: closed forms, and the optimiser behind the same
// interface when the optimise library is built.
#include <algorithm>
#include <cmath>

#include "automata/error.h"
#include "planner/steer.h"

#ifdef MDLE_PLANNER_HAS_OPTIMISE
#include "optimise/optimise.h"
#endif

namespace mdle::planner {

#ifdef MDLE_PLANNER_HAS_OPTIMISE
namespace {

/// Asks optimise::ReachTarget for the best word of length <= 2 with its
/// scaling inside the disk; the closed form answers when the solver fails.
class OptimiserSteerer final : public Steerer {
 public:
  explicit OptimiserSteerer(std::string backend) : backend_(std::move(backend)) {}
  std::string name() const override { return backend_; }
  std::optional<PartialPlan> Steer(const PlannerAlphabet& a,
                                   const SteerRequest& q) const override {
    // The closed form gives a feasible answer and the word to start from.
    std::optional<PartialPlan> closed = ClosedFormSteerer().Steer(a, q);
    optimise::OptimiseOptions opt;
    opt.backend = backend_;
    opt.starts = 1;  // the closed form, as written
    opt.max_iterations = 100;
    opt.try_dropping_atoms = false;  // the closed form's word is already the shortest that reaches
    optimise::Target target{q.target.x(), q.target.y(), std::nullopt, 1e-6};
    // Only the constant atoms: the trace atoms read the sensors.
    automata::Alphabet constant;
    std::vector<int> back;
    for (const auto& r : a.atoms()) {
      if (r.role == AtomRole::kFeedback || r.role == AtomRole::kOther) continue;
      constant.Add(a.program().alphabet[r.index]);
      back.push_back(r.index);
    }
    std::vector<double> u_max = a.is_car()
                                    ? std::vector<double>{a.limits().v_max, a.limits().steer_rate_max}
                                    : std::vector<double>{a.limits().v_max, a.limits().omega_max};
    // With a closed form, its word is optimised from its own scalings (the
    // plan as written): a few iterations of one word. Without one, every
    // word of length <= 2 (4 for the car) is searched (eq. 8).
    std::vector<int> word;
    std::vector<double> alpha, beta;
    if (closed) {
      for (const Move& m : closed->moves) {
        const auto it = std::find(back.begin(), back.end(), m.atom);
        if (it == back.end() || m.duration <= 0) continue;
        word.push_back(static_cast<int>(it - back.begin()));
        alpha.push_back(m.alpha);
        beta.push_back(m.duration / a.program().alphabet[m.atom].T);
      }
    }
    optimise::ScalingResult r;
    try {
      if (!word.empty()) {
        optimise::ScalingProblem p;
        p.model = a.program().model;
        p.alphabet = constant;
        p.start = q.state;
        p.word = word;
        p.written_alpha = alpha;
        p.written_beta = beta;
        p.target = target;
        p.u_max = u_max;
        p.lambda = q.lambda;
        p.speed_bound = q.speed;
        p.disks = {q.disk};
        r = optimise::OptimiseScaling(p, opt);
      } else {
        r = optimise::ReachTarget(a.program().model, constant, q.state, target, u_max, q.lambda,
                                  q.speed, {q.disk}, a.is_car() ? 4 : 2, opt);
      }
    } catch (const InputError&) {
      return closed;
    }
    if (!r.ok()) return closed;
    std::vector<Move> moves;
    for (const auto& item : r.behaviour.items) {
      if (!item.is_atom()) return closed;
      const int idx = back.at(item.atom.atom);
      moves.push_back(Move{idx, item.atom.alpha, item.atom.beta * a.program().alphabet[idx].T});
    }
    PartialPlan p = MakePartialPlan(a, q.state, std::move(moves), q.lambda, q.stop, backend_);
    const Point end(p.predicted_end[0], p.predicted_end[1]);
    if ((end - q.target).norm() > 1e-4 || !StaysInDisk(a, q.state, p, q.disk)) return closed;
    if (closed && closed->performance <= p.performance) return closed;
    return p;
  }

 private:
  std::string backend_;
};

}  // namespace
#endif

std::unique_ptr<Steerer> MakeSteerer(const std::string& backend, const SourceLocation& where,
                                     bool* fell_back) {
  if (fell_back) *fell_back = false;
  if (backend == "closed-form") return std::make_unique<ClosedFormSteerer>();
  MDLE_THROW_UNLESS(backend == "ipopt" || backend == "nlopt" || backend == "nlopt-cobyla", where,
                    "unknown optimiser '" + backend +
                        "' (expected closed-form, ipopt, nlopt or nlopt-cobyla)");
#ifdef MDLE_PLANNER_HAS_OPTIMISE
  return std::make_unique<OptimiserSteerer>(backend);
#else
  if (fell_back) *fell_back = true;
  return std::make_unique<ClosedFormSteerer>();
#endif
}

}  // namespace mdle::planner
