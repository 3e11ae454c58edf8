// mdle-cert/2 documents and the reports people and machines read.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "automata/plan_io.h"
#include "geometry/disks.h"
#include "verify/certify.h"

namespace mdle::verify {

namespace {

using nlohmann::ordered_json;

ordered_json Number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

ordered_json BoxJson(const std::vector<double>& lo, const std::vector<double>& hi) {
  ordered_json b = ordered_json::array();
  for (std::size_t i = 0; i < lo.size(); ++i) b.push_back({Number(lo[i]), Number(hi[i])});
  return b;
}

ordered_json Indices(const std::vector<int>& v) {
  ordered_json a = ordered_json::array();
  for (int i : v) a.push_back(i);
  return a;
}

ordered_json WitnessJson(const Witness& w) {
  return {{"atom", w.atom},
          {"name", w.name},
          {"t", w.t},
          {"point", {w.point.x(), w.point.y()}},
          {"box", BoxJson(w.lo, w.hi)},
          {"start", w.start},
          {"plan_t", {w.plan_t_lo, w.plan_t_hi}}};
}

ordered_json UnknownJson(const Unknown& u) {
  ordered_json j = {{"atom", u.atom}, {"name", u.name}, {"t", {Number(u.t0), Number(u.t1)}},
                    {"box", BoxJson(u.lo, u.hi)}, {"width", Number(u.width)},
                    {"reason", u.reason}};
  return j;
}

ordered_json RowJson(const AtomRow& r, bool starts) {
  ordered_json j = {{"atom", r.atom},
                    {"name", r.name},
                    {"alpha", r.alpha},
                    {"beta", r.beta},
                    {"t", {r.t_lo, r.t_hi}},
                    {"anytime", r.anytime},
                    {"ended_by", r.ended_by},
                    {"duration", r.duration},
                    {"pieces", r.pieces},
                    {"margin", Number(r.margin)},
                    {"disks", Indices(r.disks)},
                    {"covered", r.covered}};
  if (starts) {
    j["frames"] = Indices(r.frames);
    ordered_json s = ordered_json::array();
    for (const auto& st : r.starts) {
      ordered_json e;
      e["box"] = BoxJson(st.lo, st.hi);
      e["clocks"] = BoxJson(st.clock_lo, st.clock_hi);
      e["ended"] = st.ended >= 0 ? ordered_json(st.ended) : ordered_json(nullptr);
      s.push_back(std::move(e));
    }
    j["starts"] = std::move(s);
  }
  return j;
}

ordered_json DisksJson(const std::vector<geometry::Disk>& disks) {
  ordered_json d = ordered_json::array();
  for (const auto& disk : disks)
    d.push_back({{"center", {disk.center.x(), disk.center.y()}}, {"radius", disk.radius}});
  return {{"format", "mdle-disks/1"}, {"disks", std::move(d)}};
}

std::string Fmt(double v, const char* f = "%.6g") {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

ordered_json CertificateToJson(const Certificate& c) {
  ordered_json j;
  j["format"] = "mdle-cert/2";
  j["verdict"] = to_string(c.verdict);
  j["plan"] = automata::ProgramToJson(*c.program);
  j["disks"] = DisksJson(c.disks());
  j["initial_set"] = {{"center", c.initial.center}, {"half_widths", c.initial.half_widths}};
  ordered_json dist = ordered_json::object();
  const auto& names = c.program->model->control_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    dist[names[i]] = i < c.disturbance.size() ? c.disturbance[i] : 0.0;
  j["disturbance"] = std::move(dist);
  j["sensor_error"] = c.sensor_error;
  j["sensors"] = c.any_reading ? "any" : "infinite";
  j["timing"] = to_string(c.timing);
  ordered_json frames = ordered_json::array();
  for (const auto& f : c.frames)
    frames.push_back({{"interrupt", f.interrupt.empty() ? ordered_json(nullptr) : ordered_json(f.interrupt)},
                      {"T", Number(f.T)},
                      {"atoms", {f.first, f.last}}});
  j["frames"] = std::move(frames);
  j["initial_parts"] = c.initial_parts;
  j["collision_checked"] = c.collision_checked;
  j["collision_check"] = c.collision_check;
  if (c.collision_check != "not_run") j["robot_radius"] = c.robot_radius;
  if (c.collision_check == "failed") j["unsafe_disks"] = c.unsafe_disks;
  if (!c.case_json.is_null()) j["case"] = c.case_json;
  ordered_json atoms = ordered_json::array();
  for (const auto& r : c.atoms) atoms.push_back(RowJson(r, true));
  j["atoms"] = std::move(atoms);
  ordered_json pieces = ordered_json::array();
  for (const auto& p : c.pieces) {
    pieces.push_back({{"atom", p.atom},
                      {"start", p.start},
                      {"name", p.atom < static_cast<int>(c.atoms.size()) ? c.atoms[p.atom].name : ""},
                      {"t", {p.t0, p.t1}},
                      {"box", BoxJson(p.lo, p.hi)},
                      {"disks", Indices(p.disks)},
                      {"margin", p.margin}});
  }
  j["pieces"] = std::move(pieces);
  j["min_margin"] = Number(c.min_margin);
  if (c.witness) j["witness"] = WitnessJson(*c.witness);
  if (c.unknown) j["unknown"] = UnknownJson(*c.unknown);
  return j;
}

ordered_json ReportToJson(const Certificate& c) {
  ordered_json j;
  j["verdict"] = to_string(c.verdict);
  j["timing"] = to_string(c.timing);
  j["min_margin"] = c.ok() ? Number(c.min_margin) : ordered_json(nullptr);
  j["pieces"] = c.pieces.size();
  j["initial_set"] = {{"center", c.initial.center}, {"half_widths", c.initial.half_widths}};
  j["collision_checked"] = c.collision_checked;
  j["collision_check"] = c.collision_check;
  if (c.collision_check == "failed") j["unsafe_disks"] = c.unsafe_disks;
  ordered_json atoms = ordered_json::array();
  for (const auto& r : c.atoms) atoms.push_back(RowJson(r, false));
  j["atoms"] = std::move(atoms);
  if (c.witness) j["witness"] = WitnessJson(*c.witness);
  if (c.unknown) j["unknown"] = UnknownJson(*c.unknown);
  return j;
}

std::string FormatReport(const Certificate& c) {
  std::ostringstream o;
  o << "verdict: " << to_string(c.verdict) << " (timing " << to_string(c.timing) << ", "
    << (c.initial.is_point() ? "point start" : "initial box") << ", " << c.disks().size()
    << " disks, " << c.pieces.size() << " pieces"
    << (c.initial_parts > 1 ? ", initial box in " + std::to_string(c.initial_parts) + " parts" : "")
    << ")\n";
  if (c.ok()) o << "least margin: " << Fmt(c.min_margin) << "\n";
  if (!c.initial.is_point()) {
    o << "initial set: start +-";
    for (double h : c.initial.half_widths) o << " " << Fmt(h);
    o << "\n";
  }
  bool disturbed = false;
  for (double d : c.disturbance) disturbed = disturbed || d > 0;
  if (disturbed) {
    o << "disturbance:";
    const auto& names = c.program->model->control_names();
    for (std::size_t i = 0; i < c.disturbance.size() && i < names.size(); ++i)
      if (c.disturbance[i] > 0) o << " " << names[i] << " +-" << Fmt(c.disturbance[i]);
    o << "\n";
  }
  if (c.collision_check == "passed")
    o << "disks proven free of the world's obstacles (robot radius " << Fmt(c.robot_radius) << ")\n";
  else if (c.collision_check == "failed")
    o << "the verdict covers staying inside the sensed disks only: " << c.unsafe_disks.size()
      << " of them are NOT free of the world's obstacles (robot radius " << Fmt(c.robot_radius)
      << ")\n";
  else
    o << "obstacles not checked (no world given): the claim is about the disks only\n";
  o << "  #  atom              alpha      beta       t_end      pieces  margin       disks\n";
  for (const auto& r : c.atoms) {
    char line[160];
    std::string disks;
    for (std::size_t i = 0; i < r.disks.size(); ++i) {
      if (i == 8) {
        disks += " ...";
        break;
      }
      disks += (i ? " " : "") + std::to_string(r.disks[i]);
    }
    std::snprintf(line, sizeof line, "%3d  %-16s  %-9s  %-9s  %-9s  %6d  %-11s  %s%s\n", r.atom,
                  r.name.substr(0, 16).c_str(), Fmt(r.alpha, "%.4g").c_str(),
                  Fmt(r.beta, "%.4g").c_str(), Fmt(r.t_hi, "%.5g").c_str(), r.pieces,
                  Fmt(r.margin, "%.4g").c_str(), disks.c_str(), r.covered ? "" : "  (failed)");
    o << line;
  }
  if (c.witness) {
    const auto& w = *c.witness;
    o << "witness: from start (";
    for (std::size_t i = 0; i < w.start.size(); ++i) o << (i ? ", " : "") << Fmt(w.start[i], "%.9g");
    o << "), atom " << w.atom << " (" << w.name << ") at t = " << Fmt(w.t, "%.9g")
      << " is at (" << Fmt(w.point.x(), "%.9g") << ", " << Fmt(w.point.y(), "%.9g")
      << "), proven outside every disk\n";
  }
  if (c.unknown) {
    const auto& u = *c.unknown;
    if (u.atom >= 0)
      o << "unknown: atom " << u.atom << " (" << u.name << ") over t in [" << Fmt(u.t0, "%.9g")
        << ", " << Fmt(u.t1, "%.9g") << "]: " << u.reason << " (enclosure width "
        << Fmt(u.width) << ")\n";
    else
      o << "unknown: " << u.reason << "\n";
  }
  return o.str();
}

}  // namespace mdle::verify
