#include "planner/planner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <tuple>
#include <unordered_map>
#include <set>

#include "automata/error.h"
#include "automata/plan_io.h"
#include "geometry/predicates.h"
#include "geometry/free_disk.h"
#include "planner/hit_map.h"

#ifdef MDLE_PLANNER_HAS_VERIFY
#include "verify/certify.h"
#endif

namespace mdle::planner {

namespace {

constexpr double kPi = std::numbers::pi;
SourceLocation Loc(const std::string& file, const std::string& field) {
  SourceLocation l;
  l.file = file;
  l.field = field;
  return l;
}
using Clock = std::chrono::steady_clock;

double Number(const nlohmann::json& obj, const char* key, double fallback,
              const SourceLocation& where) {
  if (!obj.contains(key)) return fallback;
  const auto& v = obj.at(key);
  MDLE_THROW_UNLESS(v.is_number(), where.Field(key), "must be a number");
  const double d = v.get<double>();
  MDLE_THROW_UNLESS(std::isfinite(d), where.Field(key), "must be finite");
  return d;
}

Point Rotate(const Point& v, double a) {
  return Point(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y());
}

}  // namespace

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::kReached: return "reached";
    case RunStatus::kNoPath: return "no-path";
    case RunStatus::kTimeLimit: return "time-limit";
    case RunStatus::kStuck: return "stuck";
    case RunStatus::kIterationLimit: return "iteration-limit";
  }
  return "stuck";
}

const char* to_string(FreeDiskRule r) { return r == FreeDiskRule::kSound ? "sound" : "paper"; }

PlannerOptions PlannerOptions::FromCase(const geometry::Task& c, const std::string& file) {
  PlannerOptions o;
  const SourceLocation at = Loc(file, "").Field("planner");
  const nlohmann::json& p = c.planner.is_object() ? c.planner : nlohmann::json::object();
  o.lambda = c.lambda;
  MDLE_THROW_UNLESS(o.lambda >= 0 && std::isfinite(o.lambda), at.Field("lambda"),
                    "lambda must be >= 0 (seconds per atom)");
  o.max_time = c.max_time;
  MDLE_THROW_UNLESS(o.max_time > 0 && std::isfinite(o.max_time), at.Field("max_time"),
                    "max_time must be positive and finite");
  if (c.optimiser) o.optimiser = *c.optimiser;
  o.weights.k = Number(p, "k", o.weights.k, at);
  MDLE_THROW_UNLESS(o.weights.k > 0, at.Field("k"), "k must be positive");
  o.f_s = Number(p, "f_s", o.f_s, at);
  MDLE_THROW_UNLESS(o.f_s > 0, at.Field("f_s"), "f_s must be positive");
  o.gamma = Number(p, "gamma", o.gamma, at);
  MDLE_THROW_UNLESS(o.gamma > 1, at.Field("gamma"), "gamma must be > 1");
  o.disk_margin = Number(p, "disk_margin", o.disk_margin, at);
  MDLE_THROW_UNLESS(o.disk_margin > 0, at.Field("disk_margin"), "disk_margin must be positive");
  if (p.contains("weights")) {
    const auto& w = p.at("weights");
    const SourceLocation wa = at.Field("weights");
    MDLE_THROW_UNLESS(w.is_object(), wa, "must be an object");
    o.weights.eye = Number(w, "eye", o.weights.eye, wa);
    o.weights.body = Number(w, "body", o.weights.body, wa);
    o.weights.tail = Number(w, "tail", o.weights.tail, wa);
    o.weights.robot = Number(w, "robot", o.weights.robot, wa);
    o.weights.goal = Number(w, "goal", o.weights.goal, wa);
    for (double v : {o.weights.eye, o.weights.body, o.weights.tail, o.weights.robot, o.weights.goal})
      MDLE_THROW_UNLESS(v >= 0, wa, "charge weights must be >= 0");
  }
  if (p.contains("control_point")) {
    const auto& v = p.at("control_point");
    MDLE_THROW_UNLESS(v.is_string() && (v == "field-line" || v == "ray"), at.Field("control_point"),
                      "must be \"field-line\" or \"ray\"");
    o.control_point = v == "ray" ? ControlPointMode::kRay : ControlPointMode::kFieldLine;
  }
  auto choice = [&](const char* key, std::initializer_list<const char*> allowed, std::string& out) {
    if (!p.contains(key)) return;
    const auto& v = p.at(key);
    std::string list;
    bool ok = false;
    for (const char* a : allowed) {
      list += std::string(list.empty() ? "" : " or ") + "\"" + a + "\"";
      ok = ok || (v.is_string() && v.get<std::string>() == a);
    }
    MDLE_THROW_UNLESS(ok, at.Field(key), "must be " + list);
    out = v.get<std::string>();
  };
  std::string free_disk = "paper";
  choice("free_disk", {"paper", "sound"}, free_disk);
  o.free_disk = free_disk == "sound" ? FreeDiskRule::kSound : FreeDiskRule::kPaper;
  o.min_obstacle_width = c.min_obstacle_width;
  MDLE_THROW_UNLESS(o.free_disk != FreeDiskRule::kSound || o.min_obstacle_width > 0,
                    at.Field("free_disk"),
                    "\"sound\" needs the world to declare world.min_obstacle_width");
  // The default strategy is "map", but "paper" under the sound rule: its
  // disks (about 0.28 m with the default sensors, whose body rays are 30
  // degrees apart) leave the map's way too little headway (docs/DECISIONS.md).
  if (o.free_disk == FreeDiskRule::kSound) o.strategy = "paper";
  choice("strategy", {"paper", "tangent", "map"}, o.strategy);
  choice("learning", {"paper", "graph"}, o.learning);
  return o;
}

PlannerAlphabet AlphabetForCase(const geometry::Task& c, const std::string& case_file,
                                double lambda) {
  const SourceLocation at = Loc(case_file, "").Field("planner").Field("alphabet");
  MDLE_THROW_UNLESS(c.robot.radius >= 0, Loc(case_file, "robot.radius"),
                    "the robot radius must not be negative");
  if (c.planner.is_object() && c.planner.contains("alphabet")) {
    const auto& v = c.planner.at("alphabet");
    MDLE_THROW_UNLESS(v.is_string(), at, "must be a path to a program file");
    std::filesystem::path path(v.get<std::string>());
    if (path.is_relative() && !case_file.empty())
      path = std::filesystem::path(case_file).parent_path() / path;
    automata::Program p = automata::LoadProgram(path.string());
    p.lambda = lambda;
    return PlannerAlphabet(std::move(p), c.robot, at);
  }
  return PlannerAlphabet(BuiltinAlphabet(c.robot, lambda), c.robot, at);
}

nlohmann::ordered_json FiguresToJson(const RunFigures& f, bool with_ratio) {
  nlohmann::ordered_json j;
  j["reached"] = f.reached;
  j["path_length"] = f.path_length;
  j["duration"] = f.duration;
  j["plan_length"] = f.plan_length;
  j["performance"] = f.performance;
  j["partial_plans"] = f.partial_plans;
  j["disks"] = f.disks;
  j["min_clearance"] = f.min_clearance;
  j["collisions"] = f.collisions;
  j["unsafe_disks"] = f.unsafe_disks;
  j["max_intrusion"] = f.max_intrusion;
  j["free_disk"] = f.free_disk;
  j["strategy"] = f.strategy;
  j["learning"] = f.learning;
  j["wall_ms"] = f.wall_ms;
  j["planner_ms"] = f.planner_ms;
  if (with_ratio) {
    j["ratio"] = f.ratio;
    j["status"] = to_string(f.status);
    j["traces"] = f.traces;
    j["retraces"] = f.retraces;
    j["cycles"] = f.cycles;
    j["contained_dropped"] = f.contained_dropped;
    j["pairs_merged"] = f.pairs_merged;
    j["looked_ahead"] = f.looked_ahead;
    j["candidate"] = f.candidate;
  }
  return j;
}

ReactivePlanner::ReactivePlanner(geometry::Task c, PlannerAlphabet alphabet,
                                 PlannerOptions options)
    : case_(std::move(c)), alphabet_(std::move(alphabet)), options_(std::move(options)) {
  MDLE_THROW_UNLESS(case_.robot.radius >= 0, Loc("", "robot.radius"),
                    "the robot radius must not be negative");
  MDLE_THROW_UNLESS(options_.lambda >= 0, Loc("", "planner.lambda"),
                    "lambda must be >= 0");
  MDLE_THROW_UNLESS(options_.gamma > 1, Loc("", "planner.gamma"),
                    "gamma must be > 1");
  steerer_ = MakeSteerer(options_.optimiser, Loc("", "planner.optimiser"),
                         &fell_back_);
}

namespace {

// Appends `part`'s plan to `all`, mapping its atoms into `all`'s alphabet by name.
void AppendProgram(automata::Program& all, const automata::Program& part) {
  std::vector<int> map(part.alphabet.size(), -1);
  for (int i = 0; i < part.alphabet.size(); ++i) {
    const int k = all.alphabet.Find(part.alphabet[i].name);
    map[i] = k >= 0 ? k : all.alphabet.Add(part.alphabet[i]);
  }
  std::function<void(automata::Behaviour&)> remap = [&](automata::Behaviour& b) {
    for (auto& item : b.items) {
      if (item.is_atom()) {
        item.atom.atom = map.at(item.atom.atom);
      } else {
        item.behaviour = std::make_shared<automata::Behaviour>(*item.behaviour);
        remap(*item.behaviour);
      }
    }
  };
  for (automata::Behaviour b : part.plan.behaviours) {
    remap(b);
    all.plan.behaviours.push_back(std::move(b));
  }
}

// The mutable state of one run.
class Run {
 public:
  using History = std::vector<std::pair<automata::Program, automata::ExecutionResult>>;

  Run(const ReactivePlanner& planner, const Steerer& steerer, WorldModel& model, int run_index,
      geometry::SensorSource& sensors, const RunResult* best)
      : best_(best),
        best_run_(best != nullptr ? best->run_index : 0),
        p_(planner),
        c_(planner.task()),
        a_(planner.alphabet()),
        o_(planner.options()),
        steerer_(steerer),
        model_(model),
        run_(run_index),
        sensors_(sensors),
        sensing_(geometry::SensingOf(sensors)),
        goal_(c_.goal.x, c_.goal.y) {
    x_.assign(a_.model().num_states(), 0.0);
    x_[0] = c_.start.x;
    x_[1] = c_.start.y;
    x_[2] = c_.start.theta;
    base_ = a_.program();
    base_.plan = automata::Plan{};
    const automata::PlanSlots slots(a_.model());
    goal_interrupt_ = automata::Expression::Parse(
        "hypot(x - " + Fmt(goal_.x()) + ", y - " + Fmt(goal_.y()) + ") < " +
            Fmt(c_.goal.tolerance),
        slots.table);
    executed_ = base_;
    executed_.start = x_;
    stop_ = c_.robot.radius + o_.stop_margin;
    // A car cannot turn in place: it needs its least turning radius
    // L / tan(steer_max) of room to trace, so its R_crt is at least that.
    r_crit_ = c_.robot.r_crit;
    // Under the sound rule every reading loses the declared width: keep that
    // much further from obstacles, or the disks near them are empty.
    if (o_.free_disk == FreeDiskRule::kSound) {
      sound_reserve_ = o_.min_obstacle_width;
      r_crit_ += sound_reserve_;
    }
    if (a_.is_car())
      r_crit_ = std::max(r_crit_, c_.robot.radius + o_.disk_margin +
                                      a_.limits().wheelbase / std::tan(a_.limits().steer_max));
    {
      // The obstacle points of every earlier run (the world model) and of
      // this one, as the robot reads them: the way of strategy "map", and
      // for every strategy the proof behind "no-path".
      map_strategy_ = o_.strategy == "map";
      map_.emplace(c_.robot.radius, kMapClearance, kMapCell);
      map_->Cover(Here());
      map_->Cover(goal_);
      // Cover the earlier runs' points first: the grid is built once.
      for (const DiskNode& n : model_.nodes())
        for (const Point& h : n.hits) map_->Cover(h);
      for (const DiskNode& n : model_.nodes())
        for (const Point& h : n.hits) map_->Add(h);
    }
  }

  RunResult Go() {
    const auto t0 = Clock::now();
    RunResult out;
    RunFigures& f = out.figures;
    trajectory_.push_back({0.0, x_[0], x_[1], x_[2]});
    dense_ = trajectory_;
    if (run_ > 0 && o_.learn) {
      PrepareLearnedRoute(f);
      ChooseCandidate(f);
    }
    while (true) {
      if (Reached()) {
        f.status = RunStatus::kReached;
        break;
      }
      if (t_ >= o_.max_time - 1e-9) {
        f.status = RunStatus::kTimeLimit;
        break;
      }
      const double wall = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (count_ >= o_.max_partial_plans || wall > o_.max_wall_ms) {
        f.status = RunStatus::kIterationLimit;
        break;
      }
      if (no_path_) {
        f.status = RunStatus::kNoPath;
        break;
      }
      if (gave_up_) {
        f.status = RunStatus::kStuck;
        break;
      }
      if (!Step(f) && !BackOut()) {
        // Wedged in: "no-path" still when the points seen prove it.
        f.status = map_ && ProvenNoPath() ? RunStatus::kNoPath : RunStatus::kStuck;
        break;
      }
      if (o_.progress) o_.progress(run_, count_, t_, (Here() - goal_).norm());
    }
    f.reached = f.status == RunStatus::kReached;
    if (f.reached) {
      // Update world once more where the goal was reached, so a repeat run's
      // chain of disks can end in the goal region.
      const Sensed s = Sense();
      model_.Add(Disk{Here(), s.rho}, s.hits, run_);
    }
    f.duration = t_;
    f.plan_length = length_;
    f.performance = t_ + o_.lambda * length_;  // Pi = T + lambda |pi|  (eq. 7)
    f.partial_plans = count_;
    f.path_length = path_length_;
    f.disks = model_.live();
    f.free_disk = to_string(o_.free_disk);
    f.strategy = o_.strategy;
    f.learning = o_.learning;
    f.traces = traces_;
    f.retraces = retraces_;
    f.cycles = cycles_;
    f.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    f.planner_ms = std::max(0.0, f.wall_ms - world_ms_);
    out.trajectory = std::move(trajectory_);
    out.executed = std::move(executed_);
    out.certificate_disks = std::move(cert_disks_);
    out.free_disks = std::move(free_disks_);
    out.run_index = run_;
    out.dense = std::move(dense_);
    out.partial_plans = std::move(records_);
    return out;
  }

 private:
  static std::string Fmt(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }
  Point Here() const { return Point(x_[0], x_[1]); }
  // In the goal region. The goal interrupt ends a plan on the region's
  // boundary (the crossing located to the last bits), so the boundary counts,
  // to a relative 1e-9.
  bool Reached() const { return (Here() - goal_).norm() <= c_.goal.tolerance * (1 + 1e-9); }

  // A partial plan's disks: the free disk B(C, rho) it takes as obstacle-free
  // and the centre's part of it, B(C, rho - robot radius - margin).
  struct Sensed {
    geometry::Scan scan;
    double rho = 0;      // the free disk's radius (by the free_disk rule), <= r_max
    double reading = 0;  // the least reading (the paper's rho_ofd): how near obstacles are
    double r_eff = 0;  // the centre's room: rho - robot radius - margin
    std::vector<Charge> charges;
    std::vector<Point> hits;
    Point nearest = Point::Zero();
    bool any_hit = false;
  };

  void UseDisk(const Sensed& s, const Disk& centre_disk) {
    cert_disks_.push_back(centre_disk);
    free_disks_.push_back(Disk{Here(), s.rho});
  }

  Sensed Sense() const {
    Sensed s;
    const geometry::Pose pose{x_[0], x_[1], x_[2]};
    const auto t0 = Clock::now();
    s.scan = sensors_.Read(pose, false);
    world_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double r_max = c_.robot.sensors.r_max;
    s.reading = geometry::PaperFreeRadius(s.scan, r_max);
    if (o_.free_disk == FreeDiskRule::kSound) {
      // Obstacle-free by proof from the readings and what the robot already
      // knows free: its earlier sound disks and its own body.
      std::vector<Disk> memory = memory_;
      memory.push_back(Disk{Here(), c_.robot.radius});
      // Readings taken from this very centre before (the robot only turned
      // in place since: its position is the same to the bit) are rays from
      // C as well: they narrow the gaps between rays.
      if (!(scan_centre_ && *scan_centre_ == Here())) centre_rays_.clear();
      scan_centre_ = Here();
      centre_rays_.insert(centre_rays_.end(), s.scan.rays.begin(), s.scan.rays.end());
      if (centre_rays_.size() > kCentreRays)
        centre_rays_.erase(centre_rays_.begin(), centre_rays_.end() - kCentreRays);
      geometry::Scan from_here = s.scan;
      from_here.rays = centre_rays_;
      s.rho = geometry::SoundFreeRadius(from_here, Here(), r_max, o_.min_obstacle_width, memory);
      memory_.push_back(Disk{Here(), s.rho});
      if (memory_.size() > kMemory) memory_.erase(memory_.begin());
    } else {
      // Paper section 3.1: rho_ofd = the least reading (footnote 4: it can
      // miss obstacles between the rays; the ground truth counts those).
      s.rho = geometry::PaperFreeRadius(s.scan, r_max);
    }
    s.r_eff = s.rho - c_.robot.radius - o_.disk_margin;
    int n_eye = 0, n_body = 0, n_tail = 0;
    for (const auto& r : s.scan.rays) {
      n_eye += r.group == geometry::SensorGroup::kEye;
      n_body += r.group == geometry::SensorGroup::kBody;
      n_tail += r.group == geometry::SensorGroup::kTail;
    }
    double best = std::numeric_limits<double>::infinity();
    for (const auto& r : s.scan.rays) {
      if (!r.hit) continue;
      double q = 0;
      int n = 1;
      switch (r.group) {
        case geometry::SensorGroup::kEye: q = o_.weights.eye; n = n_eye; break;
        case geometry::SensorGroup::kBody: q = o_.weights.body; n = n_body; break;
        case geometry::SensorGroup::kTail: q = o_.weights.tail; n = n_tail; break;
      }
      if (o_.weights.normalise_by_rays) q /= std::max(n, 1);
      s.charges.push_back(Charge{r.end, q});
      s.hits.push_back(r.end);
      if (map_) map_->Add(r.end);
      if (r.range < best) {
        best = r.range;
        s.nearest = r.end;
        s.any_hit = true;
      }
    }
    return s;
  }

  // Executes one partial plan from x_, records it; returns the result.
  automata::ExecutionResult Execute(const std::vector<automata::Behaviour>& behaviours,
                                    PartialPlanRecord rec, bool goal_stop = true) {
    automata::Program prog = base_;
    prog.start = x_;
    prog.plan.behaviours = behaviours;
    if (goal_stop) prog.plan.interrupt = goal_interrupt_;
    return ExecuteProgram(prog, std::move(rec));
  }

  automata::ExecutionResult ExecuteProgram(const automata::Program& prog, PartialPlanRecord rec) {
    if (prog.plan.behaviours.empty()) {
      // Nothing to run (every move of the partial plan was of zero length).
      automata::ExecutionResult none;
      none.final_state = x_;
      records_.push_back(rec);
      ++count_;
      return none;
    }
    automata::ExecuteOptions eo;
    eo.sensing = sensing_;
    eo.sample_dt = o_.sample_dt / 5.0;
    eo.max_time = std::max(1e-9, o_.max_time - t_);
    const auto t0 = Clock::now();
    automata::ExecutionResult r = automata::Execute(prog, eo);
    world_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    // Update plan (Fig. 3): what actually ran.
    rec.executed_duration = r.duration;
    rec.executed_length = r.length;
    rec.skipped = r.skipped;
    if (std::getenv("MDLE_PLANNER_DEBUG"))
      std::fprintf(stderr, "%4d %-8s at (%.2f, %.2f) th %.2f rho %.3f -> (%.2f, %.2f) %s ran %.2f s len %d end (%.2f, %.2f) d_goal %.2f%s\n",
                   count_, rec.mode.c_str(), x_[0], x_[1], x_[2], rec.disk.radius, rec.target.x(),
                   rec.target.y(), rec.form.c_str(), r.duration, r.length, r.final_state[0],
                   r.final_state[1], (Point(r.final_state[0], r.final_state[1]) - goal_).norm(),
                   tracing_ ? (left_ ? " trace-left" : " trace-right") : "");
    if (rec.mode != "retrace" && rec.mode != "backout") {
      recent_.emplace_back(prog, r);
      if (recent_.size() > kRecent) recent_.erase(recent_.begin());
    }
    records_.push_back(rec);
    ++count_;
    AppendProgram(executed_, automata::ExecutedProgram(prog, r));
    // Trajectory: dense for the clearance check; every sample_dt (of the
    // partial plan's time) and at every switch for the output.
    int last_atom = -2;
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      const auto& s = r.trajectory[i];
      const double t = t_ + s.t;
      const std::array<double, 4> row{t, s.x[0], s.x[1], s.x[2]};
      const Point p(s.x[0], s.x[1]);
      const Point q(dense_.back()[1], dense_.back()[2]);
      const bool is_switch = s.executed != last_atom || i + 1 == r.trajectory.size();
      last_atom = s.executed;
      if (t <= dense_.back()[0] + 1e-12 && (p - q).norm() < 1e-12) continue;
      path_length_ += (p - q).norm();
      dense_.push_back(row);
      const double k = s.t / o_.sample_dt;
      if (is_switch || std::abs(k - std::round(k)) < 1e-6) trajectory_.push_back(row);
    }
    t_ += r.duration;
    length_ += r.length;
    x_ = r.final_state;
    return r;
  }

  // Look before going: a partial plan that first turns the robot in place by
  // more than half the eye's field of view would drive on readings taken
  // facing elsewhere. The turn runs first; the rest runs only if the target
  // is still within reach of the disk the new readings give.
  automata::ExecutionResult ExecuteLooking(const PartialPlan& pp, PartialPlanRecord rec,
                                           const Point& target, History* history) {
    auto run = [&](const std::vector<automata::Behaviour>& bs, PartialPlanRecord r) {
      automata::Program prog = base_;
      prog.start = x_;
      prog.plan.behaviours = bs;
      prog.plan.interrupt = goal_interrupt_;
      auto res = ExecuteProgram(prog, std::move(r));
      if (history) history->emplace_back(std::move(prog), res);
      return res;
    };
    if (!TurnsFirst(pp)) return run(pp.behaviours, rec);
    const std::vector<automata::Behaviour> turn(pp.behaviours.begin(), pp.behaviours.begin() + 1);
    const std::vector<automata::Behaviour> rest(pp.behaviours.begin() + 1, pp.behaviours.end());
    auto res = run(turn, rec);
    if (Reached()) return res;
    const Sensed s = Sense();
    model_.Add(Disk{Here(), s.rho}, s.hits, run_);
    UseDisk(s, Disk{Here(), std::max(s.r_eff, 1e-9)});
    rec.disk = Disk{Here(), s.rho};
    const Point to = target - Here();
    if (to.norm() < Room(s)) {
      auto more = run(rest, rec);
      more.length += res.length;
      return more;
    }
    // Out of reach of the new disk: drive towards it as far as the disk allows
    // (the robot faces it now), so a turn is never undone by the next plan.
    if (s.r_eff <= 1e-3 || to.norm() < 1e-9) return res;
    const Point part = Here() + Room(s) * to / to.norm();
    std::optional<PartialPlan> pp2 = SteerTo(part, s, a_.limits().v_max * 0.5, false);
    if (!pp2 || TurnsFirst(*pp2)) return res;
    rec.target = part;
    rec.form = pp2->form;
    auto more = run(pp2->behaviours, rec);
    more.length += res.length;
    return more;
  }

  bool TurnsFirst(const PartialPlan& pp) const {
    if (a_.is_car() || pp.behaviours.size() < 2) return false;
    double turned = 0;
    for (const Move& m : pp.moves) {
      const RoleAtom* role = nullptr;
      for (const RoleAtom& ra : a_.atoms())
        if (ra.index == m.atom) role = &ra;
      if (role == nullptr || role->role != AtomRole::kTurn || role->u0.size() < 2) break;
      turned += std::abs(m.alpha * role->u0[1]) * m.duration;
    }
    return turned > 0.5 * c_.robot.sensors.eye.fov_deg * kPi / 180.0;
  }

  std::optional<PartialPlan> SteerTo(const Point& target, const Sensed& s, double speed,
                                     bool allow_reverse) const {
    SteerRequest q;
    q.state = x_;
    q.target = target;
    q.disk = Disk{Here(), std::max(s.r_eff, 1e-9)};
    q.speed = speed;
    q.lambda = o_.lambda;
    q.allow_reverse = allow_reverse;
    q.stop = stop_;
    return steerer_.Steer(a_, q);
  }

  // Steers towards `dir` at distance `reach`, or the nearest direction that works.
  std::optional<PartialPlan> SteerToward(const Point& dir, double reach, const Sensed& s,
                                         double speed, Point* target_out) const {
    const double base = std::atan2(dir.y(), dir.x());
    for (double scale : {1.0, 0.5}) {
      for (int k = 0; k <= 12; ++k) {
        for (int sign : {1, -1}) {
          if (k == 0 && sign < 0) continue;
          const double a = base + sign * k * kPi / 12.0;
          const Point t = Here() + scale * reach * Point(std::cos(a), std::sin(a));
          if (auto pp = SteerTo(t, s, speed, a_.is_car())) {
            if (target_out) *target_out = t;
            return pp;
          }
        }
      }
    }
    // Straight ahead or straight back: always within reach of a car.
    for (double a : {x_[2], x_[2] + kPi}) {
      const Point t = Here() + reach * Point(std::cos(a), std::sin(a));
      if (auto pp = SteerTo(t, s, speed, true)) {
        if (target_out) *target_out = t;
        return pp;
      }
    }
    return std::nullopt;
  }

  bool Step(RunFigures& f) {
    if (replay_) return Replay();
    if (route_active_ && StepLearned(f)) return true;
    const Sensed s = LookAround(Sense());
    model_.Add(Disk{Here(), s.rho}, s.hits, run_);
    const double d_goal = (Here() - goal_).norm();
    if (s.r_eff <= 1e-3) {
      // No room at all (cannot happen after a plan of ours; a start too close
      // to an obstacle): back away from the nearest obstacle by turning only.
      return false;
    }
    if (map_strategy_) return MapStep(s);
    if (!tracing_) {
      const int visits = model_.VisitsAt(Here(), run_);
      if (visits >= o_.cycle_visits && s.any_hit) {
        // Global level: the robot keeps coming back here; trace the boundary
        // with the bug-style leave condition on the best distance so far.
        ++cycles_;
        StartTrace(s, /*strict=*/true);
      } else if (s.reading <= r_crit_ && s.any_hit && d_goal > s.r_eff &&
                 (s.nearest - Here()).dot(goal_ - Here()) > 0) {
        // rho <= r_crit with the obstacle between the robot and the goal.
        StartTrace(s, /*strict=*/false);
      }
    }
    if (tracing_) return TraceStep(s, f);
    return FieldStep(s);
  }

  // Sound rule, unicycle: the sound radius is often limited by the gaps
  // between rays, not by the readings (an obstacle of the declared width
  // could hide in a gap). Turning in place keeps the centre to the bit, so the
  // rays read after the turn are rays from the same centre and fall into the
  // gaps (Sense merges them): the robot turns by half the widest gap, at most
  // 15 degrees, and reads again, up to kLooks times at a centre while the
  // radius stays well under what the readings allow and keeps growing.
  Sensed LookAround(Sensed s) {
    if (o_.free_disk != FreeDiskRule::kSound || a_.is_car() || Reached()) return s;
    const auto turns = a_.WithRole(AtomRole::kTurn);
    if (turns.empty() || turns.front()->u0.size() < 2 || turns.front()->u0[1] == 0) return s;
    const RoleAtom* t = turns.front();
    const double w_max = a_.limits().omega_max;
    for (int look = 0; look < kLooks; ++look) {
      const double allowed = std::min(s.reading, c_.robot.sensors.r_max) - o_.min_obstacle_width;
      if (!(s.rho < 0.8 * allowed)) break;
      std::vector<double> angles;
      for (const auto& r : centre_rays_) angles.push_back(std::fmod(std::fmod(r.angle, 2 * kPi) + 2 * kPi, 2 * kPi));
      if (angles.size() < 2) break;
      std::sort(angles.begin(), angles.end());
      double gap = angles.front() + 2 * kPi - angles.back();
      for (std::size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
      const double delta = std::min(0.5 * gap, kPi / 12);
      if (delta < 1e-3) break;
      std::vector<Move> moves{Move{t->index, w_max / t->u0[1], delta / w_max}};
      PartialPlan pp = MakePartialPlan(a_, x_, std::move(moves), o_.lambda, 0.0, "look");
      PartialPlanRecord rec{"look", Disk{Here(), s.rho}, Here(), pp.form, pp.duration, 0, pp.length, 0, 0};
      UseDisk(s, Disk{Here(), std::max(s.r_eff, 1e-9)});
      const Point before = Here();
      automata::Program prog = base_;
      prog.start = x_;
      prog.plan.behaviours = pp.behaviours;
      const automata::ExecutionResult r = ExecuteProgram(prog, rec);
      // While tracing, a look is one of the trace's partial plans: a retrace
      // turns it back too.
      if (tracing_) history_.emplace_back(std::move(prog), r);
      const Sensed next = Sense();
      if (!(Here() == before)) return next;  // moved (cannot happen when turning in place)
      const bool grew = next.rho > s.rho + 1e-9;
      s = next;
      if (!grew) break;
    }
    return s;
  }

  // How far a partial plan may go in the free disk of radius r_eff: the disk
  // margin short of its boundary, or a thousandth of it in a tight spot, so the
  // executed path never ends on the boundary of the disk that certifies it.
  double Room(const Sensed& s) const {
    return s.r_eff - o_.disk_margin > 0.02 ? s.r_eff - o_.disk_margin : (1.0 - 1e-3) * s.r_eff;
  }

  // strategy "tangent": TangentBug's heading (Kamon, Rivlin, Rimon 1998) as
  // the control point: towards the end of the sensed free space along a ray
  // that minimises the length through it plus the straight distance on to
  // the goal; straight to the goal when the rays beside its bearing see past
  // it. The last heading is kept while it scores within 2% of the best, so two
  // near-equal ends do not alternate.
  ControlPoint TangentPoint(const Sensed& s, double reach) {
    ControlPoint cp;
    const Point here = Here();
    const Point to_goal = goal_ - here;
    const double dg = to_goal.norm();
    if (dg <= reach) {
      cp.point = goal_;
      cp.direction = to_goal / std::max(dg, 1e-12);
      cp.goal_inside = true;
      return cp;
    }
    const double keep = c_.robot.radius + o_.disk_margin;
    const double bearing = std::atan2(to_goal.y(), to_goal.x());
    // The free length towards the goal: the least reading within the widest
    // gap between rays around its bearing.
    double toward = c_.robot.sensors.r_max, nearest = kPi;
    for (const auto& r : s.scan.rays) nearest = std::min(nearest, std::abs(WrapAngle(r.angle - bearing)));
    for (const auto& r : s.scan.rays)
      if (std::abs(WrapAngle(r.angle - bearing)) <= nearest + 0.2) toward = std::min(toward, r.range);
    double best = std::numeric_limits<double>::infinity(), best_angle = bearing;
    auto offer = [&](double angle, double length) {
      if (length <= 0) return;
      const Point end = here + length * Point(std::cos(angle), std::sin(angle));
      double score = length + (goal_ - end).norm();
      if (tangent_heading_ && std::abs(WrapAngle(angle - *tangent_heading_)) < 1e-9) score /= 1.02;
      if (score < best) {
        best = score;
        best_angle = angle;
      }
    };
    if (toward - keep >= std::min(dg, c_.robot.sensors.r_max) - 1e-9) offer(bearing, std::min(dg, toward));
    for (const auto& r : s.scan.rays) {
      const double length = r.hit ? r.range - keep : r.range;
      offer(r.angle, length);
      // Keep to the previous heading when it is still a ray's.
    }
    if (tangent_heading_) {
      double along = c_.robot.sensors.r_max;
      for (const auto& r : s.scan.rays)
        if (std::abs(WrapAngle(r.angle - *tangent_heading_)) < 0.2) along = std::min(along, r.hit ? r.range - keep : r.range);
      offer(*tangent_heading_, along);
    }
    tangent_heading_ = best_angle;
    cp.direction = Point(std::cos(best_angle), std::sin(best_angle));
    cp.point = here + reach * cp.direction;
    return cp;
  }

  // strategy "map": along the shortest way to the goal through space no
  // ray has seen an obstacle in (planner/hit_map.h), as far as the free disk
  // reaches; "no-path" when the sensed obstacle points close every way.
  bool MapStep(const Sensed& s) {
    const double reach = Room(s);
    // The way keeps the room the robot needs to move on: a free disk of more
    // than its radius and twice the disk margin.
    const HitMap::Way way = map_->Plan(Here(), goal_, c_.goal.tolerance, 2 * o_.disk_margin + 0.02);
    if (!way.found) {
      if (ProvenNoPath())
        no_path_ = true;
      else
        // Every way left passes a place the robot found it could not pass,
        // and the readings do not prove there is no path: stuck, no claim.
        gave_up_ = true;
      return true;
    }
    // Where the way leaves the disk of radius reach.
    const Point here = Here();
    Point target = way.points.back();
    bool goal_inside = (goal_ - here).norm() <= reach;
    if (goal_inside) {
      target = goal_;
    } else {
      for (std::size_t i = 1; i < way.points.size(); ++i) {
        const Point a = way.points[i - 1], b = way.points[i];
        if ((b - here).norm() <= reach) continue;
        // a is inside (or the start), b outside: the crossing of |a + t (b - a) - here| = reach.
        const Point d = b - a, m = a - here;
        const double qa = d.squaredNorm(), qb = m.dot(d), qc = m.squaredNorm() - reach * reach;
        const double t = qa > 0 ? std::clamp((-qb + std::sqrt(std::max(0.0, qb * qb - qa * qc))) / qa, 0.0, 1.0) : 0.0;
        target = a + t * d;
        break;
      }
    }
    if (!goal_inside) target = Centred(target, reach);
    const Forces forces = ForcesAt(here, s.charges, goal_, o_.weights);
    const double speed = std::max(0.2 * a_.limits().v_max,
                                  SpeedBound(forces, a_.limits().v_max, o_.weights.k));
    Point aim = target;
    std::optional<PartialPlan> pp = SteerTo(aim, s, speed, false);
    if (!pp) pp = SteerToward(target - here, reach, s, speed, &aim);
    if (!pp) return false;
    PartialPlanRecord rec{goal_inside ? "goal" : "map", Disk{here, s.rho}, aim, pp->form,
                          pp->duration, 0, pp->length, 0, 0};
    UseDisk(s, Disk{here, std::max(s.r_eff, 1e-9)});
    const auto r = ExecuteLooking(*pp, rec, aim, nullptr);
    // No headway twice running: the way passes where the robot cannot; close
    // that place to the way (the readings alone do not close it).
    if ((Here() - here).norm() < std::min(0.01, 0.2 * reach)) {
      if (++map_idle_ >= 2) {
        map_->Block(aim, c_.robot.radius + o_.disk_margin);
        map_idle_ = 0;
      }
    } else {
      map_idle_ = 0;
    }
    return r.length > 0 || Reached() || ++idle_ < 3;
  }

  // No path from here to the goal region keeps the robot's radius from the
  // obstacle points seen (planner/hit_map.h). Noisy readings put the points
  // up to a few sigma off: the proof keeps that much less than the radius.
  bool ProvenNoPath() const {
    const double r = c_.robot.radius - 3.0 * c_.robot.sensors.noise_sigma;
    return map_->ProvenNoPath(Here(), goal_, c_.goal.tolerance, r);
  }

  // In a passage barely wider than the robot the way (on a grid) can run a
  // few centimetres off its middle, where the free disk leaves no room: the
  // control point moves across the heading, up to 15 cm, to where it is
  // furthest from the obstacle points seen.
  Point Centred(const Point& target, double reach) const {
    const Point here = Here();
    const Point d = target - here;
    if (d.norm() < 1e-9) return target;
    const double tight = c_.robot.radius + 2 * o_.disk_margin + 0.12;
    double best = map_->NearestSeen(target);
    if (best >= tight) return target;
    const Point n = Rotate(d / d.norm(), kPi / 2);
    Point out = target;
    for (int k = -15; k <= 15; ++k) {
      Point q = target + 0.01 * k * n;
      if ((q - here).norm() > reach) q = here + reach * (q - here).normalized();
      const double c = map_->NearestSeen(q);
      if (c > best + 1e-9) {
        best = c;
        out = q;
      }
    }
    return out;
  }

  bool FieldStep(const Sensed& s) {
    const double reach = Room(s);
    const ControlPoint cp =
        o_.strategy == "tangent"
            ? TangentPoint(s, reach)
            : FindControlPoint(Here(), reach, s.charges, goal_, o_.weights, o_.control_point);
    const Forces forces = ForcesAt(Here(), s.charges, goal_, o_.weights);
    const double speed = std::max(0.2 * a_.limits().v_max,
                                  SpeedBound(forces, a_.limits().v_max, o_.weights.k));
    Point target = cp.point;
    std::optional<PartialPlan> pp = SteerTo(target, s, speed, false);
    if (!pp) pp = SteerToward(cp.point - Here(), reach, s, speed, &target);
    if (!pp) return false;
    PartialPlanRecord rec{cp.goal_inside ? "goal" : "field", Disk{Here(), s.rho}, target, pp->form,
                          pp->duration, 0, pp->length, 0, 0};
    UseDisk(s, Disk{Here(), std::max(s.r_eff, 1e-9)});
    const auto r = ExecuteLooking(*pp, rec, target, nullptr);
    return r.length > 0 || Reached() || ++idle_ < 3;
  }

  void StartTrace(const Sensed& s, bool strict) {
    tracing_ = true;
    ++traces_;
    trace_init_ = Here();
    trace_start_goal_ = (Here() - goal_).norm();
    best_goal_ = std::min(best_goal_, trace_start_goal_);
    strict_ = strict;
    f_s_ = o_.f_s;
    trace_len_ = 0;
    far_from_init_ = false;
    loops_ = 0;
    history_.clear();
    // Trace the way whose tangent points more towards the goal.
    const Point n = (s.nearest - Here()).normalized();
    const Point g = (goal_ - Here()).normalized();
    left_ = Rotate(n, -kPi / 2).dot(g) >= Rotate(n, kPi / 2).dot(g);
    if (o_.strategy == "tangent") {
      // TangentBug: follow the boundary the way of the best end of the sensed
      // free space.
      const ControlPoint cp = TangentPoint(s, std::max(Room(s), 1e-3));
      left_ = Rotate(n, -kPi / 2).dot(cp.direction) >= Rotate(n, kPi / 2).dot(cp.direction);
    }
  }

  bool GoalDirectionFree(const Sensed& s) const {
    const Point to = goal_ - Here();
    const double d = to.norm();
    const double bearing = std::atan2(to.y(), to.x());
    // The ray nearest the goal's bearing must see nothing before the goal
    // (or its full range).
    double best = kPi;
    const geometry::RayReading* ray = nullptr;
    for (const auto& r : s.scan.rays) {
      if (r.group == geometry::SensorGroup::kTail) continue;
      const double diff = std::abs(WrapAngle(r.angle - bearing));
      if (diff < best) {
        best = diff;
        ray = &r;
      }
    }
    if (ray == nullptr || best > 0.35) return false;
    return !ray->hit || ray->range >= std::min(d, c_.robot.sensors.r_max) - 1e-9;
  }

  bool TraceStep(const Sensed& s, RunFigures& f) {
    const double d_goal = (Here() - goal_).norm();
    const double f_now = (Here() - trace_init_).norm();  // f = D(X_robot, X_init)
    if (f_now > 2.0 * o_.trace_step) far_from_init_ = true;
    // Leave: heading to the goal is free again and the robot is closer to it
    // than where the trace began (bug-style; strict: than ever before).
    const double ref = strict_ ? best_goal_ : trace_start_goal_;
    const bool leave = trace_len_ > o_.trace_step && d_goal < ref - 0.05 && GoalDirectionFree(s);
    if (leave) {
      tracing_ = false;
      best_goal_ = std::min(best_goal_, d_goal);
      return FieldStep(s);
    }
    if (far_from_init_ && f_now < o_.trace_step) {
      // Back at X_init after going round: the boundary closes on itself.
      far_from_init_ = false;
      if (++loops_ >= 2) {
        // "no-path" only with a proof from the points seen; else the run
        // ends stuck, claiming nothing.
        if (ProvenNoPath())
          no_path_ = true;
        else
          gave_up_ = true;
        return true;
      }
    }
    if (f_now > f_s_ && !history_.empty()) {
      // f > f_s: retrace the trace's partial plans in reverse with -alpha
      // (drift-free: back to X_init), trace the other way, f_s <- gamma f_s.
      ++retraces_;
      for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
        automata::Program back = automata::Retrace(it->first, it->second);
        if (back.plan.behaviours.empty()) continue;
        back.start = x_;
        PartialPlanRecord rec{"retrace", Disk{Here(), s.rho}, Point(back.start[0], back.start[1]),
                              "retrace", 0, 0, 0, 0, 0};
        ExecuteProgram(back, rec);
      }
      history_.clear();
      left_ = !left_;
      f_s_ *= o_.gamma;
      far_from_init_ = false;
      trace_len_ = 0;
      return true;
    }
    if (!s.any_hit) {
      // Lost the boundary (a convex corner): leave the trace.
      tracing_ = false;
      return FieldStep(s);
    }
    // Closed loop on the readings: go along the tangent of the nearest
    // obstacle point, corrected to keep it at the set distance.
    const Point toward = s.nearest - Here();
    const double dist = toward.norm();
    const Point n = toward / std::max(dist, 1e-12);
    const Point tangent = Rotate(n, left_ ? -kPi / 2 : kPi / 2);
    double d_set = 0.5 * (c_.robot.radius + r_crit_) + o_.disk_margin + sound_reserve_;
    // In a passage narrower than twice that, keep to its middle: the reading
    // opposite the nearest one bounds the set distance.
    double opposite = c_.robot.sensors.r_max, best_diff = kPi;
    for (const auto& r : s.scan.rays) {
      if (r.group == geometry::SensorGroup::kTail) continue;
      const double diff =
          std::abs(WrapAngle(r.angle - std::atan2(-toward.y(), -toward.x())));
      if (diff < best_diff) {
        best_diff = diff;
        opposite = r.range;
      }
    }
    if (best_diff < 0.4) d_set = std::min(d_set, 0.5 * (dist + opposite));
    Point dir = tangent + 1.5 * (dist - d_set) / std::max(d_set, 1e-3) * n;
    dir.normalize();
    const double reach = std::min(o_.trace_step, Room(s));
    Point target;
    const double speed = std::max(0.3, 0.5 * a_.limits().v_max);
    std::optional<PartialPlan> pp = SteerToward(dir, reach, s, speed, &target);
    if (!pp) return false;
    PartialPlanRecord rec{"trace", Disk{Here(), s.rho}, target, pp->form, pp->duration, 0,
                          pp->length, 0, 0};
    UseDisk(s, Disk{Here(), std::max(s.r_eff, 1e-9)});
    const Point before = Here();
    (void)ExecuteLooking(*pp, rec, target, &history_);
    trace_len_ += (Here() - before).norm();
    (void)f;
    return true;
  }

  // ---- the car in tight space ----

  // When no partial plan moves the robot: back out along the retrace of the
  // last partial plans (the swept path is known free) until the free disk
  // leaves room to manoeuvre, then turn (three-point turns for the car) to
  // a heading along the nearest obstacle's boundary, the side nearer the
  // goal (the trace's side when tracing). False when there is nothing to
  // back out along or the budget of back-outs is spent.
  bool BackOut() {
    if (recent_.empty() || backouts_ >= kMaxBackouts) return false;
    ++backouts_;
    if (map_strategy_) map_->Block(Here(), c_.robot.radius + o_.disk_margin);
    const double room = 0.5 * (r_crit_ - c_.robot.radius - o_.disk_margin);
    while (!recent_.empty()) {
      automata::Program back = automata::Retrace(recent_.back().first, recent_.back().second);
      recent_.pop_back();
      if (back.plan.behaviours.empty()) continue;
      back.start = x_;
      PartialPlanRecord rec{"backout", Disk{Here(), 0}, Point(back.start[0], back.start[1]),
                            "retrace", 0, 0, 0, 0, 0};
      ExecuteProgram(back, rec);
      if (Sense().r_eff >= room) break;
    }
    // The trace's history is no longer where the robot is.
    history_.clear();
    const Sensed s = Sense();
    if (!s.any_hit || s.r_eff <= 1e-3) return true;
    const Point n = (s.nearest - Here()).normalized();
    const Point g = (goal_ - Here()).normalized();
    bool left = Rotate(n, -kPi / 2).dot(g) >= Rotate(n, kPi / 2).dot(g);
    if (tracing_) left = left_;
    // Backing out again and again at the same place: try the other side.
    if (backouts_ % 3 == 0) {
      left = !left;
      if (tracing_) left_ = left;
    }
    // Along the boundary, bent away from it.
    const Point want = Rotate(n, left ? -2.0 * kPi / 3.0 : 2.0 * kPi / 3.0);
    Reorient(std::atan2(want.y(), want.x()), s);
    return true;
  }

  // Turns towards `heading` inside the free disk with the least heading
  // error (then Pi): turn in place for the unicycle; arcs at the steering
  // limits alternating forward and reverse (three-point turns) for the car.
  void Reorient(double heading, const Sensed& s) {
    const Disk disk{Here(), s.r_eff};
    const ControlLimits& lim = a_.limits();
    std::optional<PartialPlan> best;
    double best_err = std::abs(WrapAngle(heading - x_[2]));
    auto offer = [&](std::vector<Move> moves, const char* form) {
      PartialPlan p = MakePartialPlan(a_, x_, std::move(moves), o_.lambda, 0.0, form);
      const double err = std::abs(WrapAngle(heading - p.predicted_end[2]));
      if (err > best_err - 1e-3 && !(best && err < best_err + 1e-3 &&
                                     p.performance < best->performance))
        return;
      if (!StaysInDisk(a_, x_, p, disk)) return;
      best_err = err;
      best = std::move(p);
    };
    if (!a_.is_car()) {
      for (const RoleAtom* t : a_.WithRole(AtomRole::kTurn)) {
        const double ang = WrapAngle(heading - x_[2]);
        const double w = ang >= 0 ? lim.omega_max : -lim.omega_max;
        offer({Move{t->index, w / t->u0[1], std::abs(ang) / lim.omega_max}}, "turn");
      }
    } else {
      const double kmax = std::tan(lim.steer_max) / lim.wheelbase;
      const double v = 0.5 * lim.v_max;
      const double sign = WrapAngle(heading - x_[2]) >= 0 ? 1.0 : -1.0;
      for (const RoleAtom* st : a_.WithRole(AtomRole::kSteer)) {
        for (const RoleAtom* dr : a_.WithRole(AtomRole::kStraight)) {
          for (int first : {1, -1}) {
            for (double psi : {kPi / 24.0, kPi / 12.0, kPi / 8.0, kPi / 6.0, kPi / 4.0}) {
              std::vector<Move> moves;
              double phi = x_[3];
              for (int arc = 0; arc < 8; ++arc) {
                const int dir = arc % 2 == 0 ? first : -first;
                const double phi_lim = dir * sign * lim.steer_max;
                const double delta = phi_lim - phi;
                const double rate = delta >= 0 ? lim.steer_rate_max : -lim.steer_rate_max;
                moves.push_back(Move{st->index, rate / st->u0[1],
                                     std::abs(delta) / lim.steer_rate_max});
                moves.push_back(Move{dr->index, dir * v / dr->u0[0], psi / kmax / v});
                phi = phi_lim;
                offer(moves, "three-point");
              }
            }
          }
        }
      }
    }
    if (!best) return;
    PartialPlanRecord rec{"reorient", Disk{Here(), s.rho}, Here(), best->form, best->duration, 0,
                          best->length, 0, 0};
    UseDisk(s, disk);
    Execute(best->behaviours, rec);
  }

  // ---- section 3.4: the learned route over earlier runs' disks ----

  void PrepareLearnedRoute(RunFigures& f) {
    imagined_.clear();
    guess_.reset();
    f.contained_dropped += model_.RemoveContained();  // (i)
    const double margin = c_.robot.radius + o_.disk_margin;
    std::vector<int> index;
    safe_ = model_.Shrunk(margin, &index);
    paper_learning_ = o_.learning == "paper";
    // "graph": the shortest chain of overlapping disks over every run's;
    // "paper" (section 3.4): the disks of the best earlier run in the order
    // it visited them (after (i)), shortened by (ii)-(iii) within them.
    const std::vector<int> chain = paper_learning_ ? VisitedChain(index)
                                                   : WorldModel::ShortestChain(safe_, Here(), goal_);
    if (chain.empty()) return;
    route_ = RouteThroughChain(safe_, chain, Here(), goal_);
    chain_ = chain;
    route_at_ = 0;
    route_active_ = route_.points.size() >= 2;
    union_ = geometry::DiskUnion(safe_);
    // The learned hops are checked against the union of every safe disk.
    for (std::size_t i = 0; i < index.size(); ++i) {
      if (!used_nodes_.insert(index[i]).second) continue;  // already in (a replan)
      cert_disks_.push_back(safe_[i]);
      free_disks_.push_back(model_.nodes()[index[i]].disk);
    }
    std::vector<Disk> inner;
    for (const auto& d : safe_)
      if (d.radius > 0.02) inner.push_back(Disk{d.center, d.radius - 0.01});
    inner_ = geometry::DiskUnion(inner);
    // Every obstacle point the sensors returned in earlier runs: a learned
    // hop keeps the robot's body clear of them (the disks alone can hold
    // obstacles the rays missed, paper footnote 4).
    hit_cells_.clear();
    hit_cell_ = c_.robot.radius + o_.disk_margin + kCornerReserve;
    for (const DiskNode& n : model_.nodes())
      for (const Point& h : n.hits)
        hit_cells_[HitCell(std::floor(h.x() / hit_cell_), std::floor(h.y() / hit_cell_))].push_back(h);
    if (map_strategy_ && !paper_learning_ && route_active_) {
      // "graph" with strategy map: also the shortest way through the union of
      // the safe disks on the map's grid, clear of every point and link seen;
      // the route whose imagined run has the lower Pi is taken.
      const HitMap::Way way = map_->WayInDisks(Here(), goal_, c_.goal.tolerance, safe_,
                                               c_.robot.radius + o_.disk_margin + kCornerReserve);
      if (way.found && way.points.size() >= 2) {
        DiskRoute chain_route = route_;
        const auto chain_guess = ImagineRoute();
        std::vector<Imagined> chain_hops = imagined_;
        route_.points = way.points;
        route_.disk_of.assign(way.points.size(), 0);
        route_.ends_at_goal = true;
        const auto way_guess = ImagineRoute();
        const auto [pi_chain, chain_ends, chain_rest] = chain_guess;
        const auto [pi_way, way_ends, way_rest] = way_guess;
        const bool chain_better = (chain_ends && !way_ends) ||
                                  (chain_ends == way_ends && pi_chain <= pi_way);
        if (chain_better) {
          route_ = std::move(chain_route);
          imagined_ = std::move(chain_hops);
        }
        guess_ = chain_better ? chain_guess : way_guess;
      }
    }
  }

  // No obstacle point seen before lies within the robot's radius, the disk
  // margin and the corner reserve of the segment [a, b].
  bool ClearOfKnownHits(const Point& a, const Point& b) const {
    const double keep = c_.robot.radius + o_.disk_margin + kCornerReserve;
    const double xmin = std::min(a.x(), b.x()) - keep, xmax = std::max(a.x(), b.x()) + keep;
    const double ymin = std::min(a.y(), b.y()) - keep, ymax = std::max(a.y(), b.y()) + keep;
    const Point d = b - a;
    const double len2 = d.squaredNorm();
    // The cells of side `keep` that meet the segment's box grown by keep.
    const double i0 = std::floor(xmin / hit_cell_), i1 = std::floor(xmax / hit_cell_);
    const double j0 = std::floor(ymin / hit_cell_), j1 = std::floor(ymax / hit_cell_);
    for (double j = j0; j <= j1; ++j)
      for (double i = i0; i <= i1; ++i) {
        const auto it = hit_cells_.find(HitCell(i, j));
        if (it == hit_cells_.end()) continue;
        for (const Point& h : it->second) {
          if (h.x() < xmin || h.x() > xmax || h.y() < ymin || h.y() > ymax) continue;
          const double t = len2 > 0 ? std::clamp((h - a).dot(d) / len2, 0.0, 1.0) : 0.0;
          if ((a + t * d - h).norm() < keep) return false;
        }
      }
    return true;
  }

  // The key of the cell (i, j) (whole numbers held as doubles) of hit_cells_.
  static std::uint64_t HitCell(double i, double j) {
    return (static_cast<std::uint64_t>(static_cast<std::int64_t>(i)) << 32) ^
           static_cast<std::uint32_t>(static_cast<std::int64_t>(j));
  }

  // The safe disks (indices into safe_) of the best earlier run in visiting
  // order, from the first holding the robot; `index` maps safe_ to nodes.
  std::vector<int> VisitedChain(const std::vector<int>& index) const {
    std::vector<int> chain;
    const int run = best_ != nullptr ? best_run_ : 0;
    for (int i = 0; i < static_cast<int>(index.size()); ++i)
      if (model_.nodes()[index[i]].run == run) chain.push_back(i);
    std::size_t first = 0;
    while (first < chain.size() && !((Here() - safe_[chain[first]].center).norm() <
                                     safe_[chain[first]].radius))
      ++first;
    if (first == chain.size()) return {};
    chain.erase(chain.begin(), chain.begin() + static_cast<long>(first));
    return chain;
  }

  // Where a learned hop may go: some of the safe disks (all of them for
  // "graph" learning; for "paper", those of the route from the hop's first
  // point to its last, section 3.4 (ii)-(iii)).
  struct Region {
    const std::vector<Disk>& safe;
    const std::vector<Disk>& inner;    // safe shrunk by 1 cm: the float prefilter
    const geometry::DiskUnion* exact;  // the union of safe, or null (built when needed)
  };
  Region Whole() const { return Region{safe_, inner_.disks(), &union_}; }

  static bool InAny(const std::vector<Disk>& disks, const Point& p) {
    for (const Disk& d : disks)
      if ((p - d.center).squaredNorm() < d.radius * d.radius) return true;
    return false;
  }

  // Whether the partial plan's centre path stays in the region: exact for
  // straight moves and turns in place, sampled (with a margin over the
  // spacing) for arcs.
  bool PlanInUnion(const PartialPlan& pp, const std::vector<double>& from, const Region& region) const {
    std::vector<double> x = from;
    for (const Move& m : pp.moves) {
      const std::vector<double> y = Flow(a_, x, m);
      const Point a(x[0], x[1]), b(y[0], y[1]);
      const bool straight = std::abs(y[2] - x[2]) < 1e-12;
      if (straight) {
        if (!ClearOfKnownHits(a, b)) return false;
        if (!geometry::inexact::SegmentInUnion(a, b, region.inner)) return false;
        if (!SegmentInSafeUnion(a, b, region)) return false;
      } else {
        // Samples 5 mm apart along the path (its length is at most
        // v_max times the duration; the chord alone undercounts a long arc).
        const double path = std::max((b - a).norm(), a_.limits().v_max * std::abs(m.duration));
        const int n = std::max(2, static_cast<int>(std::ceil(path / 0.005)));
        Point prev = a;
        for (int i = 0; i <= n; ++i) {
          Move part = m;
          part.duration = m.duration * i / n;
          const auto z = Flow(a_, x, part);
          const Point here(z[0], z[1]);
          if (!InAny(region.inner, here) || !ClearOfKnownHits(prev, here)) return false;
          prev = here;
        }
      }
      x = y;
    }
    return true;
  }

  // Exactly: the segment lies in the union of the safe disks. First against
  // the few disks a greedy walk along it picks (their union is a subset, so
  // a yes is sound), then against all of them.
  bool SegmentInSafeUnion(const Point& a, const Point& b, const Region& region) const {
    const std::vector<Disk>& safe = region.safe;
    const Point d = b - a;
    const double len2 = d.squaredNorm();
    std::vector<Disk> cover;
    double t = 0;
    while (len2 > 0 && t < 1.0 && cover.size() < 64) {
      const Point p = a + t * d;
      double best_exit = t;
      int best = -1;
      for (int i = 0; i < static_cast<int>(safe.size()); ++i) {
        const Disk& c = safe[i];
        const Point m = p - c.center;
        if (m.squaredNorm() > c.radius * c.radius) continue;
        // Exit of the line a + s d from the disk: the larger root.
        const double bq = m.dot(d), cq = m.squaredNorm() - c.radius * c.radius;
        const double disc = bq * bq - len2 * cq;
        const double exit = t + (-bq + std::sqrt(std::max(0.0, disc))) / len2;
        if (exit > best_exit) {
          best_exit = exit;
          best = i;
        }
      }
      if (best < 0) break;
      cover.push_back(safe[best]);
      t = best_exit;
    }
    // Interval arithmetic decides nearly always; where it cannot (a tangency,
    // or disks that coincide to rounding, which also defeat any floating-point
    // prefilter), the exact rational test decides. An uncertain answer is
    // never taken as a yes.
    if (len2 > 0 && t >= 1.0) {
      const geometry::DiskUnion few(cover);
      const std::optional<bool> inside = few.ContainsSegmentIfCertain(a, b);
      if (inside ? *inside : few.ContainsSegment(a, b)) return true;
    }
    if (region.exact) {
      if (auto c = region.exact->ContainsSegmentIfCertain(a, b)) return *c;
      return region.exact->ContainsSegment(a, b);
    }
    return geometry::DiskUnion(safe).ContainsSegment(a, b);
  }

  // The next learned hop from state x at route point `at`: (ii)/(iii), the
  // furthest route point reachable inside the union; else (a car in a narrow
  // stretch) a manoeuvre inside one safe disk holding both x and a later
  // route point (reverse arcs and three-point turns allowed).
  struct Hop {
    PartialPlan plan;
    int to = 0;
    bool manoeuvre = false;
  };
  std::optional<Hop> NextHop(const std::vector<double>& x, int at) const {
    const int n = static_cast<int>(route_.points.size());
    const Point here(x[0], x[1]);
    // "paper": the disks of the route from P_at to P_j.
    std::vector<Disk> sub_safe, sub_inner;
    auto region_to = [&](int j) {
      if (!paper_learning_) return Whole();
      sub_safe.clear();
      sub_inner.clear();
      const int lo = std::min(route_.disk_of[at], route_.disk_of[j]);
      const int hi = std::max(route_.disk_of[at], route_.disk_of[j]);
      for (int k = lo; k <= hi; ++k) {
        const Disk& d = safe_[chain_[k]];
        sub_safe.push_back(d);
        if (d.radius > 0.02) sub_inner.push_back(Disk{d.center, d.radius - 0.01});
      }
      return Region{sub_safe, sub_inner, nullptr};
    };
    for (int j = n - 1; j > at; --j) {
      const Region region = region_to(j);
      // Cheap first: the straight segment to P_j must lie in the union.
      // (floating point over the disks shrunk by 1 cm; the hop chosen is
      // then checked exactly).
      if (j > at + 1 && !geometry::inexact::SegmentInUnion(here, route_.points[j], region.inner))
        continue;
      if (auto hop = HopInUnion(x, route_.points[j], Disk{here, 1e9}, false, region))
        return Hop{std::move(*hop), j, false};
    }
    for (int j = n - 1; j > at; --j) {
      const Region region = region_to(j);
      const Point target = route_.points[j];
      const Disk* home = nullptr;
      for (const Disk& d : region.safe) {
        if ((here - d.center).norm() >= d.radius || (target - d.center).norm() >= d.radius) continue;
        if (home == nullptr || d.radius > home->radius) home = &d;
      }
      if (home == nullptr) continue;
      if (auto hop = HopInUnion(x, target, *home, true, region)) return Hop{std::move(*hop), j, true};
    }
    return std::nullopt;
  }

  // The learned route as it would run with no interrupt: its Pi, and
  // whether it ends in the goal region; when it ends short of it, the Pi of
  // a last turn and straight leg to the goal region is added, and the bool
  // says false.
  // The hops it imagined are kept (imagined_), so the run drives them without
  // finding them again while it is where the imagined run was.
  std::tuple<double, bool, double> ImagineRoute() const {
    std::vector<double> x = x_;
    int at = 0;
    double pi = 0;
    const int n = static_cast<int>(route_.points.size());
    imagined_.clear();
    while (at < n - 1) {
      std::optional<Hop> hop = NextHop(x, at);
      if (!hop) break;
      imagined_.push_back(Imagined{x, at, *hop});
      pi += hop->plan.performance;
      x = hop->plan.predicted_end;
      at = hop->to;
      if ((Point(x[0], x[1]) - goal_).norm() < c_.goal.tolerance) return {pi, true, 0.0};
    }
    const double rest = std::max(0.0, (Point(x[0], x[1]) - goal_).norm() - c_.goal.tolerance);
    return {pi + rest / a_.limits().v_max + kPi / a_.limits().omega_max + 2 * o_.lambda, false,
            rest};
  }

  // The imagined hop from state x at route point `at`, if the imagined run
  // passed there (to a micrometre), else a new one.
  std::optional<Hop> HopFrom(const std::vector<double>& x, int at) const {
    for (const Imagined& im : imagined_) {
      if (im.at != at || im.from.size() != x.size()) continue;
      bool same = true;
      for (std::size_t i = 0; i < x.size() && same; ++i) same = std::abs(im.from[i] - x[i]) <= 1e-6;
      if (same) return im.hop;
    }
    return NextHop(x, at);
  }

  // Learning that never loses: the best earlier run's executed plan, which
  // reached the goal, is a candidate beside the learned route; the run takes
  // the route only if, run without interrupts, it ends in the goal with a
  // lower Pi, and the earlier plan only if it is certified to stay inside
  // that run's disks.
  void ChooseCandidate(RunFigures& f) {
    f.candidate = route_active_ ? "route" : "none";
    if (best_ == nullptr || !best_->figures.reached || best_->executed.plan.behaviours.empty())
      return;
    if (route_active_) {
      const auto [pi, ends_in_goal, rest] = guess_ ? *guess_ : ImagineRoute();
      if (std::getenv("MDLE_PLANNER_DEBUG"))
        std::fprintf(stderr, "learned route: predicted Pi %.3f, ends in the goal %d; best earlier Pi %.3f\n",
                     pi, ends_in_goal ? 1 : 0, best_->figures.performance);
      // A route that ends short of the goal leaves a reactive tail to run,
      // whose cost is only guessed: it is taken only when that tail is
      // within half the sensor range and the route promises a tenth less.
      // The route is taken only when its imagined plan is certified to stay
      // inside the safe disks; else the earlier plan, if that is certified.
      const bool promising = (ends_in_goal && pi < best_->figures.performance) ||
                             (!ends_in_goal && rest <= 0.5 * c_.robot.sensors.r_max &&
                              pi < 0.9 * best_->figures.performance);
      if (promising && RouteIsCertified()) return;
    }
    if (!ReplayIsCertified()) return;
    route_active_ = false;
    replay_ = true;
    f.candidate = "first-run";
  }

  // The imagined route (its hops run one after another without interrupts)
  // certified to keep the robot's centre inside the safe disks.
  bool RouteIsCertified() const {
#ifdef MDLE_PLANNER_HAS_VERIFY
    if (imagined_.empty()) return false;
    automata::Program prog = base_;
    prog.start = x_;
    prog.plan.behaviours.clear();
    for (const Imagined& im : imagined_)
      prog.plan.behaviours.insert(prog.plan.behaviours.end(), im.hop.plan.behaviours.begin(),
                                  im.hop.plan.behaviours.end());
    if (prog.plan.behaviours.empty()) return false;
    verify::CertifyOptions co;
    co.timing = verify::Timing::kExecuted;
    co.budget_ms = 3000;
    co.max_initial_parts = 1;
    return verify::Certify(prog, safe_, co).verdict == verify::Verdict::kCertified;
#else
    return false;
#endif
  }

  bool ReplayIsCertified() const {
#ifdef MDLE_PLANNER_HAS_VERIFY
    automata::Program prog = best_->executed;
    prog.start = x_;
    verify::CertifyOptions co;
    co.timing = verify::Timing::kExecuted;
    co.budget_ms = 3000;
    co.max_initial_parts = 1;
    const verify::Certificate cert = verify::Certify(prog, best_->certificate_disks, co);
    return cert.verdict == verify::Verdict::kCertified;
#else
    return false;
#endif
  }

  bool Replay() {
    replay_ = false;
    automata::Program prog = best_->executed;
    prog.start = x_;
    prog.plan.interrupt = goal_interrupt_;
    cert_disks_.insert(cert_disks_.end(), best_->certificate_disks.begin(),
                       best_->certificate_disks.end());
    free_disks_.insert(free_disks_.end(), best_->free_disks.begin(), best_->free_disks.end());
    PartialPlanRecord rec{"replay", Disk{Here(), 0}, goal_, "first-run", best_->figures.duration, 0,
                          best_->figures.plan_length, 0, 0};
    ExecuteProgram(prog, rec);
    return true;
  }

  bool StepLearned(RunFigures& f) {
    const int n = static_cast<int>(route_.points.size());
    if (route_at_ >= n - 1) {
      route_active_ = false;
      return false;
    }
    const Sensed s = Sense();
    model_.Add(Disk{Here(), s.rho}, s.hits, run_);
    std::optional<Hop> hop = HopFrom(x_, route_at_);
    if (!hop) {
      route_active_ = false;
      return false;
    }
    if (!hop->manoeuvre && hop->to == route_at_ + 2) ++f.pairs_merged;
    if (!hop->manoeuvre && hop->to >= route_at_ + 3) ++f.looked_ahead;
    TakeHop(f, s, hop->plan, hop->to);
    return true;
  }

  // The closed-form partial plan from x to `target` within `disk` of least Pi
  // whose path stays in the union of the safe disks (each union check is
  // exact, so as few as possible are made).
  std::optional<PartialPlan> HopInUnion(const std::vector<double>& x, const Point& target,
                                        const Disk& disk, bool reverse, const Region& region) const {
    SteerRequest q;
    q.state = x;
    q.target = target;
    q.disk = disk;
    q.speed = a_.limits().v_max;
    q.lambda = o_.lambda;
    q.allow_reverse = reverse;
    q.stop = stop_;
    auto candidates = ClosedFormSteerer().Candidates(a_, q);
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& x, const auto& y) { return x.performance < y.performance; });
    for (auto& pp : candidates)
      if (PlanInUnion(pp, x, region)) return std::move(pp);
    return std::nullopt;
  }

  // Drives a learned hop to route point j.
  void TakeHop(RunFigures& f, const Sensed& s, const PartialPlan& pp, int j) {
    const Point target = route_.points[j];
    PartialPlanRecord rec{"learned", Disk{Here(), s.rho}, target, pp.form, pp.duration, 0,
                          pp.length, 0, 0};
    Execute(pp.behaviours, rec);
    ++f.learned_hops;
    route_at_ = j;
    if ((Here() - target).norm() > 1e-3 && !Reached()) {
      // Interrupted (an obstacle the disks missed): plan the route again from
      // here over the world model, which now holds what stopped the robot.
      route_active_ = false;
      if (++replans_ <= kMaxReplans) PrepareLearnedRoute(f);
    }
  }

  struct Imagined {
    std::vector<double> from;
    int at = 0;
    Hop hop;
  };
  mutable std::vector<Imagined> imagined_;  // the hops of the last imagined run
  std::optional<std::tuple<double, bool, double>> guess_;  // its Pi, end, rest
  const RunResult* best_ = nullptr;
  int best_run_ = 0;  // which run best_ was
  bool replay_ = false, paper_learning_ = false;
  const ReactivePlanner& p_;
  const geometry::Task& c_;
  const PlannerAlphabet& a_;
  const PlannerOptions& o_;
  const Steerer& steerer_;
  WorldModel& model_;
  int run_;
  geometry::SensorSource& sensors_;
  automata::SensingFunction sensing_;
  Point goal_;
  automata::Program base_, executed_;
  std::optional<automata::Expression> goal_interrupt_;
  double stop_ = 0, r_crit_ = 0, sound_reserve_ = 0;
  std::optional<double> tangent_heading_;
  // strategy "map": the sensed obstacle points (mutable: every reading adds).
  static constexpr double kMapCell = 0.1, kMapClearance = 0.35;
  mutable std::optional<HitMap> map_;
  bool map_strategy_ = false;
  int map_idle_ = 0;
  bool gave_up_ = false;
  static constexpr int kMaxReplans = 8;
  // Learned hops keep this much more from known obstacle points: a convex
  // corner between two returns sticks out beyond both (m).
  static constexpr double kCornerReserve = 0.03;
  int replans_ = 0;
  std::set<int> used_nodes_;  // world-model nodes whose disks the learned route used
  std::vector<double> x_;
  double t_ = 0, path_length_ = 0;
  int length_ = 0, count_ = 0, idle_ = 0;
  std::vector<std::array<double, 4>> trajectory_, dense_;
  std::vector<Disk> cert_disks_, free_disks_;
  // The sound rule's memory: earlier sound disks of this run (by odometry).
  static constexpr std::size_t kMemory = 48;
  mutable std::vector<Disk> memory_;
  // Every ray read from scan_centre_ since the robot last moved (sound rule).
  mutable std::optional<Point> scan_centre_;
  mutable std::vector<geometry::RayReading> centre_rays_;
  static constexpr std::size_t kCentreRays = 720;
  static constexpr int kLooks = 3;
  std::vector<PartialPlanRecord> records_;
  // Tracing.
  bool tracing_ = false, strict_ = false, left_ = true, far_from_init_ = false, no_path_ = false;
  Point trace_init_ = Point::Zero();
  double trace_start_goal_ = 0, best_goal_ = std::numeric_limits<double>::infinity();
  double f_s_ = 0, trace_len_ = 0;
  int loops_ = 0, traces_ = 0, retraces_ = 0, cycles_ = 0;
  History history_;
  // Backing out: the last partial plans as they ran.
  static constexpr std::size_t kRecent = 12;
  static constexpr int kMaxBackouts = 50;
  std::vector<std::pair<automata::Program, automata::ExecutionResult>> recent_;
  int backouts_ = 0;
  // Learning.
  bool route_active_ = false;
  DiskRoute route_;
  std::vector<int> chain_;
  int route_at_ = 0;
  std::vector<Disk> safe_;
  // Every obstacle point seen in earlier runs, by cell of side hit_cell_.
  std::unordered_map<std::uint64_t, std::vector<Point>> hit_cells_;
  double hit_cell_ = 1.0;
  // Time spent running the partial plans (the robot driving, its interrupts
  // reading the sensors) and reading the sensors: the robot's, not the planner's.
  mutable double world_ms_ = 0;
  geometry::DiskUnion union_, inner_;
};

}  // namespace

RunResult ReactivePlanner::Run(WorldModel& model, int run_index, geometry::SensorSource& sensors,
                               const RunResult* best) const {
  class Run run(*this, *steerer_, model, run_index, sensors, best);
  return run.Go();
}

std::vector<RunResult> ReactivePlanner::RunRepeated(int runs, geometry::SensorSource& sensors,
                                                    WorldModel* model_out) const {
  WorldModel model;
  std::vector<RunResult> out;
  for (int k = 0; k < runs; ++k) {
    // The best earlier run that reached (least Pi) is the learned run's fallback.
    const RunResult* best = nullptr;
    for (const RunResult& r : out)
      if (r.figures.reached && (!best || r.figures.performance < best->figures.performance)) best = &r;
    RunResult next = Run(model, k, sensors, best);
    out.push_back(std::move(next));
    const double first = out.front().figures.path_length;
    out.back().figures.ratio = first > 0 ? out.back().figures.path_length / first : 1.0;
  }
  if (model_out) *model_out = std::move(model);
  return out;
}

}  // namespace mdle::planner
