#include "geometry/disks.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <queue>

namespace mdle::geometry {

using nlohmann::json;

std::string_view to_string(DiskOrigin o) {
  return o == DiskOrigin::kVerified ? "verified" : "readings";
}

FreeDisk VerifiedFreeDisk(const World& w, const Point& center, double rho_hint) {
  FreeDisk d;
  d.rho = rho_hint;
  d.origin = DiskOrigin::kVerified;
  d.disk = {center, ExactFreeRadius(w, center, rho_hint)};
  d.verified = d.disk.radius > 0;
  return d;
}

bool Verify(FreeDisk& d, const World& w) {
  d.verified = d.disk.radius > 0 && ExactDiskIsFree(w, d.disk.center, d.disk.radius);
  return d.verified;
}

DiskNetwork::DiskNetwork(std::vector<FreeDisk> disks) : disks_(std::move(disks)) { RebuildLinks(); }

std::vector<Disk> DiskNetwork::PlainDisks() const {
  std::vector<Disk> out;
  out.reserve(disks_.size());
  for (const FreeDisk& d : disks_) out.push_back(d.disk);
  return out;
}

DiskNetwork::DiskNetwork(std::vector<FreeDisk> disks, std::vector<std::pair<int, int>> links)
    : disks_(std::move(disks)) {
  SetLinks(std::move(links));
}

int DiskNetwork::Add(FreeDisk d) {
  const int k = static_cast<int>(disks_.size());
  for (int i = 0; i < k; ++i)
    if (DisksOverlap(disks_[i].disk, d.disk)) links_.push_back({i, k});
  disks_.push_back(std::move(d));
  return k;
}

void DiskNetwork::RebuildLinks() {
  links_.clear();
  if (disks_.empty()) return;
  const DiskUnion u(PlainDisks());
  for (size_t j = 0; j < disks_.size(); ++j) {
    const Disk& d = disks_[j].disk;
    const Box b{d.center.x() - d.radius, d.center.y() - d.radius, d.center.x() + d.radius,
                d.center.y() + d.radius};
    for (int i : u.Candidates(b))
      if (i < static_cast<int>(j) && DisksOverlap(disks_[i].disk, d))
        links_.push_back({i, static_cast<int>(j)});
  }
  std::sort(links_.begin(), links_.end());
}

void DiskNetwork::SetLinks(std::vector<std::pair<int, int>> links) {
  for (auto& [i, j] : links)
    if (i > j) std::swap(i, j);
  std::sort(links.begin(), links.end());
  links.erase(std::unique(links.begin(), links.end()), links.end());
  links_ = std::move(links);
}

json ToJson(const DiskNetwork& n) {
  json disks = json::array();
  for (const FreeDisk& d : n.disks()) {
    json jd = {{"center", {d.disk.center.x(), d.disk.center.y()}}, {"radius", d.disk.radius}};
    jd["origin"] = std::string(to_string(d.origin));
    jd["verified"] = d.verified;
    if (d.rho != d.disk.radius) jd["rho"] = d.rho;
    if (!d.readings.empty()) jd["readings"] = d.readings;
    disks.push_back(jd);
  }
  json links = json::array();
  for (const auto& [i, j] : n.links()) links.push_back({i, j});
  return {{"format", "mdle-disks/1"}, {"disks", disks}, {"links", links}};
}

namespace {
// `at()` gives the field's location; it is built only for a message.
template <class Where>
double Finite(const json& j, Where&& at) {
  if (!j.is_number())
    throw InputError(at(), "expected a number, got " + std::string(j.type_name()));
  const double x = j.get<double>();
  MDLE_THROW_UNLESS(std::isfinite(x), at(), "must be finite");
  return x;
}
}  // namespace

DiskNetwork ParseDisks(const json& j, const std::string& file) {
  const SourceLocation root{file, 0, 0, {}};
  MDLE_THROW_UNLESS(j.is_object(), root, "expected an object");
  MDLE_THROW_UNLESS(j.contains("format"), root.Field("format"), "missing required field");
  MDLE_THROW_UNLESS(j["format"] == "mdle-disks/1", root.Field("format"),
                    "unknown format " + j["format"].dump() + " (expected \"mdle-disks/1\")");
  MDLE_THROW_UNLESS(j.contains("disks") && j["disks"].is_array(), root.Field("disks"),
                    "expected an array of disks");
  std::vector<FreeDisk> disks;
  const json& jd = j["disks"];
  disks.reserve(jd.size());
  for (size_t i = 0; i < jd.size(); ++i) {
    // Locations are built only for a message: a large file has many disks.
    auto at = [&] { return root.Field("disks").Field("[" + std::to_string(i) + "]"); };
    auto field = [&](const char* k) { return [&, k] { return at().Field(k); }; };
    const json& d = jd[i];
    MDLE_THROW_UNLESS(d.is_object(), at(), "expected an object");
    for (auto it = d.begin(); it != d.end(); ++it) {
      const std::string& k = it.key();
      MDLE_THROW_UNLESS(k == "center" || k == "radius" || k == "origin" || k == "verified" ||
                            k == "rho" || k == "readings",
                        at().Field(k), "unknown field (known: center, radius, origin, verified, rho, readings)");
    }
    const auto c_it = d.find("center");
    const auto r_it = d.find("radius");
    MDLE_THROW_UNLESS(c_it != d.end(), at().Field("center"), "missing required field");
    MDLE_THROW_UNLESS(r_it != d.end(), at().Field("radius"), "missing required field");
    const json& c = *c_it;
    MDLE_THROW_UNLESS(c.is_array() && c.size() == 2, at().Field("center"), "expected [x, y]");
    FreeDisk f;
    f.disk.center = {Finite(c[0], [&] { return at().Field("center").Field("[0]"); }),
                     Finite(c[1], [&] { return at().Field("center").Field("[1]"); })};
    f.disk.radius = Finite(*r_it, field("radius"));
    MDLE_THROW_UNLESS(f.disk.radius > 0, at().Field("radius"), "must be positive");
    f.rho = f.disk.radius;
    if (d.size() > 2) {
      if (d.contains("origin")) {
        MDLE_THROW_UNLESS(d["origin"] == "readings" || d["origin"] == "verified",
                          at().Field("origin"), "expected \"readings\" or \"verified\"");
        f.origin = d["origin"] == "verified" ? DiskOrigin::kVerified : DiskOrigin::kReadings;
      }
      if (d.contains("verified")) {
        MDLE_THROW_UNLESS(d["verified"].is_boolean(), at().Field("verified"),
                          "expected true or false");
        f.verified = d["verified"].get<bool>();
      }
      if (d.contains("rho")) f.rho = Finite(d["rho"], field("rho"));
      if (d.contains("readings")) {
        MDLE_THROW_UNLESS(d["readings"].is_array(), at().Field("readings"), "expected an array");
        for (size_t k = 0; k < d["readings"].size(); ++k)
          f.readings.push_back(Finite(d["readings"][k], [&] {
            return at().Field("readings").Field("[" + std::to_string(k) + "]");
          }));
      }
    }
    disks.push_back(std::move(f));
  }
  if (!j.contains("links")) return DiskNetwork(std::move(disks));
  // Links from the file: checked, not recomputed.
  const SourceLocation lat = root.Field("links");
  MDLE_THROW_UNLESS(j["links"].is_array(), lat, "expected an array of [i, j]");
  std::vector<std::pair<int, int>> links;
  const long long count = static_cast<long long>(disks.size());
  for (size_t k = 0; k < j["links"].size(); ++k) {
    auto at = [&] { return lat.Field("[" + std::to_string(k) + "]"); };
    const json& l = j["links"][k];
    MDLE_THROW_UNLESS(l.is_array() && l.size() == 2 && l[0].is_number_integer() &&
                          l[1].is_number_integer(),
                      at(), "expected [i, j] with integer indices");
    const long long a = l[0].get<long long>(), b = l[1].get<long long>();
    MDLE_THROW_UNLESS(a >= 0 && a < count && b >= 0 && b < count, at(),
                      "index out of range (" + std::to_string(count) + " disks)");
    MDLE_THROW_UNLESS(a != b, at(), "a disk cannot link to itself");
    links.push_back({static_cast<int>(a), static_cast<int>(b)});
  }
  return DiskNetwork(std::move(disks), std::move(links));
}

DiskNetwork LoadDisks(const std::string& path) {
  return ParseDisks(ParseJsonText(ReadTextFile(path), path), path);
}

void SaveDisks(const DiskNetwork& n, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  MDLE_THROW_UNLESS(out.good(), (SourceLocation{path, 0, 0, {}}), "cannot write file");
  out << ToJson(n).dump(2) << "\n";
  MDLE_THROW_UNLESS(out.good(), (SourceLocation{path, 0, 0, {}}), "cannot write file");
}

}  // namespace mdle::geometry
