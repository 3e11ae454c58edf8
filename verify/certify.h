#pragma once
/// @file The disk-union certifier: proves that every trajectory of a plan from
/// an initial set stays inside a union of closed disks, or shows a point where
/// one leaves, or says where the proof did not go through.
///
/// A certificate is never wrong: when the proof does not go through the
/// verdict is `violated` (with a witness proven outside every disk) or
/// `unknown`, never `certified`. Enclosures are outward-rounded intervals
/// (verify/interval.h); containment is decided exactly (geometry/predicates.h).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "automata/executor.h"
#include "automata/plan.h"
#include "geometry/predicates.h"
#include "geometry/types.h"

namespace mdle::verify {

/// Which switching times the certificate covers. Both follow the plan's own
/// semantics along every trajectory (an atom ends at the first time its
/// condition, an enclosing behaviour's or the plan's, or a timer ends it),
/// proven from the certifier's enclosures; they differ in what a sensor reads.
enum class Timing {
  kExecuted,  ///< sensors read what the executor reads: +infinity without a world, any reading with one
  kAny,       ///< sensors are free inputs: any reading at any time, so interrupts that read them may fire at any moment
};
[[nodiscard]] const char* to_string(Timing t);
/// "executed" or "any". @throws InputError naming `where` otherwise.
Timing ParseTiming(std::string_view text, const SourceLocation& where = {});

enum class Verdict { kCertified, kViolated, kUnknown };
[[nodiscard]] const char* to_string(Verdict v);

/// The initial set: the box center +- half_widths (one entry per state
/// component; 0 for an exact component). A point when all half widths are 0.
struct InitialSet {
  std::vector<double> center;
  std::vector<double> half_widths;
  [[nodiscard]] bool is_point() const;
};

/// Sensor readings the enclosures assume for `eye`, `body`, `tail`, `ofd`.
/// Without a world every reading is +infinity (as the executor's); with a
/// world a reading may be anything in [0, +infinity] (sound, coarse).
enum class SensorBounds { kNone, kAnyReading };

struct CertifyOptions {
  Timing timing = Timing::kExecuted;
  /// Half widths around the program's start; empty: the start point. May give
  /// dx, dy, dtheta only (the other components exact) or every component.
  std::vector<double> initial_half_widths;
  /// The world's sensors (null: no world). When set, or under any timing, or
  /// with sensor_bounds kAnyReading, the enclosures take every reading in
  /// [0, +infinity] (which covers any sensor error); without, +infinity.
  /// Used only to guide how the initial box is split, never in a proof.
  automata::SensingFunction sensing;
  SensorBounds sensor_bounds = SensorBounds::kNone;
  /// Per control, in the model's order: the applied control may be off from
  /// sat(alpha U) by any measurable signal within [-b, b] at every instant.
  /// Empty: the program's `uncertainty.disturbance`, else none.
  std::vector<double> disturbance;
  /// Every sensor reading may be off by up to this; unset: the program's
  /// `uncertainty.sensor_error`, else 0.
  std::optional<double> sensor_error;
  /// Wall-clock budget of the whole search, milliseconds (then `unknown`).
  int budget_ms = 10000;
  /// With a world: proves each disk, inflated by the robot radius, free of
  /// obstacles: `disk_is_free(center, radius + robot_radius)`.
  std::function<bool(const geometry::Point&, double)> disk_is_free;
  /// True: a disk not proven free makes the verdict unknown. False (the
  /// planner's sensed disks): the verdict covers staying inside the disks and
  /// the certificate says separately which disks are not free.
  bool disks_must_be_free = true;
  double robot_radius = 0.0;
  /// The mdle-case/1 document of the world, stored in the certificate so
  /// recheck can rerun the executor with the same sensors (null: none).
  nlohmann::json case_json;
  // Search limits.
  /// Initial box: when the whole box gives `unknown`, bisect it (the widest
  /// component first, widths weighted by how far a float run moves the
  /// trajectory's (x, y) per unit of that component) into at most this many
  /// parts, each certified on its own; 1: no subdivision.
  int max_initial_parts = 64;
  int max_initial_depth = 16;    ///< bisections of any one part of the initial box
  int max_depth = 40;            ///< time bisections per piece
  int max_pieces = 200000;       ///< pieces over the whole plan before giving up
  int max_start_boxes = 8;       ///< any timing: boxes kept per atom start set
  double min_step = 1e-9;        ///< feedback atoms: smallest integration step, seconds
  double max_step = 0.05;        ///< feedback atoms: largest integration step, seconds
};

/// One piece of trajectory: atom `atom` over [t0, t1] (time since the atom
/// started) from start box `start` lies in `box`, which lies in the union of
/// `disks` (each box corner-checked exactly against one of them).
struct Piece {
  int atom = 0;       ///< executed atom (executed timing) or plan atom in order (any)
  int start = 0;      ///< index of the atom's start box
  double t0 = 0, t1 = 0;
  std::vector<double> lo, hi;  ///< the state box
  std::vector<int> disks;      ///< disks covering the box's (x, y)
  double margin = 0;           ///< lower bound on the distance to the union's boundary
};

/// Per-atom summary for reports.
struct AtomRow {
  int atom = 0;
  std::string name;
  double alpha = 1, beta = 1;
  double t_lo = 0, t_hi = 0;  ///< switching-time enclosure: it ends in [t_lo, t_hi] (atom time)
  bool anytime = false;       ///< any timing: may end at any moment in [0, t_hi]
  std::string ended_by;       ///< how it may end: "timer", "interrupt", "behaviour", "plan", "skipped", joined by '|'
  double duration = 0;        ///< beta T
  /// The enclosing behaviours and plan that can end it (ids in pre-order,
  /// outermost first; see Certificate::frames).
  std::vector<int> frames;
  /// The sets its trajectories start in: a state box, each frame's elapsed
  /// time, and `ended` (the frame whose end the trajectory is passing
  /// through, skipping this atom; -1: none).
  struct Start {
    std::vector<double> lo, hi;
    std::vector<double> clock_lo, clock_hi;  ///< one per entry of `frames`
    int ended = -1;
  };
  std::vector<Start> starts;
  int pieces = 0;
  double margin = 0;          ///< least margin over its pieces (NaN if none)
  std::vector<int> disks;     ///< union of its pieces' disks
  bool covered = false;       ///< every piece proven inside
};

/// A point proven outside every disk, reached at time t of atom `atom`.
/// `start` is a point of the initial set; the trajectory from it (under no
/// disturbance, or one the certificate names) is at `point`'s box at atom
/// time t of the plan's atom `atom` (flattened order), plan time in
/// [plan_t_lo, plan_t_hi]: proven from a point-start enclosure whose
/// switching was decided for certain.
struct Witness {
  int atom = 0;
  std::string name;
  double t = 0;
  geometry::Point point = geometry::Point::Zero();
  std::vector<double> lo, hi;  ///< the state enclosure at t (inside it: `point`)
  std::vector<double> start;   ///< the start state of the witness trajectory
  double plan_t_lo = 0, plan_t_hi = 0;
};

/// Where the proof did not go through.
struct Unknown {
  int atom = 0;
  std::string name;
  double t0 = 0, t1 = 0;
  std::vector<double> lo, hi;  ///< the last enclosure tried
  double width = 0;            ///< its largest (x, y) width, how coarse it grew
  std::string reason;
};

struct Certificate {
  Verdict verdict = Verdict::kUnknown;
  [[nodiscard]] bool ok() const { return verdict == Verdict::kCertified; }
  /// The certified program and the disk union, shared (not copied) with the
  /// caller's Certifier or shared_ptr.
  std::shared_ptr<const automata::Program> program;
  std::shared_ptr<const geometry::DiskUnion> disk_union;
  [[nodiscard]] const std::vector<geometry::Disk>& disks() const { return disk_union->disks(); }
  InitialSet initial;
  int initial_parts = 1;                ///< parts of the initial box certified one by one
  /// The behaviours and plan with an interrupt or timer, in pre-order (the
  /// plan first when it has one): what AtomRow::frames and Start::ended name.
  struct Frame {
    std::string interrupt;  ///< empty: none
    double T = std::numeric_limits<double>::infinity();
    int first = 0, last = 0;  ///< the atoms it holds, flattened order
  };
  std::vector<Frame> frames;
  Timing timing = Timing::kExecuted;
  std::vector<double> disturbance;      ///< per control bound (0: none)
  bool any_reading = false;             ///< sensors enclosed as any reading in [0, inf) (else +inf)
  double sensor_error = 0;
  std::vector<Piece> pieces;
  std::vector<AtomRow> atoms;
  double min_margin = 0;                ///< least margin over all pieces (certified)
  std::optional<Witness> witness;       ///< violated
  std::optional<Unknown> unknown;       ///< unknown
  bool collision_checked = false;       ///< disks proven free of the world's obstacles
  /// "passed" (every disk proven free), "failed" (some are not: unless
  /// CertifyOptions::disks_must_be_free is false the verdict is then
  /// unknown) or "not_run" (no world given).
  std::string collision_check = "not_run";
  std::vector<int> unsafe_disks;        ///< "failed": every disk not proven free
  double robot_radius = 0;
  nlohmann::json case_json;             ///< the world, when given
};

/// Certifies `program` against the union of `disks` (builds the union's
/// index once; the certificate keeps a copy of the program).
/// @throws InputError for bad options (initial box of the wrong size, negative
///   half widths, no disks) or a program the executor rejects.
Certificate Certify(const automata::Program& program, const std::vector<geometry::Disk>& disks,
                    const CertifyOptions& options = {});
/// The same against a prebuilt union, shared with the certificate: no copy of
/// the disks or the program. @pre program and disks are not null
Certificate Certify(std::shared_ptr<const automata::Program> program,
                    std::shared_ptr<const geometry::DiskUnion> disks, const CertifyOptions& options = {});

/// Certifies many programs against one union of disks, indexed once (the
/// planner, batches, the benchmark).
class Certifier {
 public:
  /// @throws InputError if there are no disks or a disk is malformed
  explicit Certifier(std::vector<geometry::Disk> disks);
  explicit Certifier(std::shared_ptr<const geometry::DiskUnion> disks);

  [[nodiscard]] const geometry::DiskUnion& disk_union() const { return *union_; }
  /// Copies the program into the certificate.
  [[nodiscard]] Certificate Certify(const automata::Program& program,
                                    const CertifyOptions& options = {}) const;
  /// Shares the program with the certificate (no copy).
  [[nodiscard]] Certificate Certify(std::shared_ptr<const automata::Program> program,
                                    const CertifyOptions& options = {}) const;

 private:
  std::shared_ptr<const geometry::DiskUnion> union_;
};

/// The mdle-cert/2 document (docs/schema/mdle-cert-2.schema.json).
nlohmann::ordered_json CertificateToJson(const Certificate& cert);

struct RecheckResult {
  bool valid = false;         ///< a certified certificate whose every claim re-checked
  Verdict claimed = Verdict::kUnknown;
  std::vector<std::string> failures;  ///< what did not re-check, first failures first
  int pieces_checked = 0;
  [[nodiscard]] bool ok() const { return valid; }
};

/// Re-checks an mdle-cert/2 document from scratch, trusting only its plan,
/// disks, initial set, timing (and case, for sensors): reruns the executor for
/// durations, recomputes every enclosure, checks the pieces cover every atom's
/// whole time span, each listed box contains the recomputed enclosure, and
/// each box lies in its listed disks exactly.
/// @throws InputError if the document is malformed (not mdle-cert/2, or the old mdle-cert/1; a bad plan).
RecheckResult Recheck(const nlohmann::json& cert, const std::string& file = "");

/// A report a person reads: verdict, a table of atoms with margins and disks.
std::string FormatReport(const Certificate& cert);

/// The report as JSON for `mdle verify --json`: verdict, min_margin, per-atom
/// rows, witness / unknown.
nlohmann::ordered_json ReportToJson(const Certificate& cert);

}  // namespace mdle::verify
