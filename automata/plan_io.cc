#include "automata/plan_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "automata/input_file.h"
#include "automata/language.h"

namespace mdle::automata {

namespace internal {

bool IsReservedWord(std::string_view word) {
  static const std::set<std::string_view> kWords = {
      "model", "start", "lambda", "u_max", "atom", "behaviour", "behavior",
      "plan",  "until", "for"};
  return kWords.count(word) > 0;
}

bool IsValidName(std::string_view name) {
  if (name.empty() || name.size() > 200) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(name.front())) return false;
  for (char c : name)
    if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
  return !IsReservedWord(name);
}

bool SameBehaviour(const Behaviour& a, const Behaviour& b) {
  if (a.name != b.name || a.items.size() != b.items.size() || a.T != b.T) return false;
  if (a.interrupt.has_value() != b.interrupt.has_value()) return false;
  if (a.interrupt && !(*a.interrupt == *b.interrupt)) return false;
  for (std::size_t i = 0; i < a.items.size(); ++i) {
    const BehaviourItem& x = a.items[i];
    const BehaviourItem& y = b.items[i];
    if (x.is_atom() != y.is_atom()) return false;
    if (x.is_atom()) {
      if (x.atom.atom != y.atom.atom || x.atom.alpha != y.atom.alpha ||
          x.atom.beta != y.atom.beta || std::signbit(x.atom.alpha) != std::signbit(y.atom.alpha))
        return false;
    } else if (x.behaviour != y.behaviour && !SameBehaviour(*x.behaviour, *y.behaviour)) {
      return false;
    }
  }
  return true;
}

namespace {
void CollectNamed(const Behaviour& b, std::map<std::string, const Behaviour*>* seen,
                  const Program& program) {
  if (!b.name.empty()) {
    MDLE_THROW_UNLESS(IsValidName(b.name), b.where.Field("name"),
                      "behaviour name '" + b.name +
                          "' must be letters, digits and '_' (not starting with a digit) and "
                          "not a reserved word");
    MDLE_THROW_UNLESS(program.alphabet.Find(b.name) < 0, b.where.Field("name"),
                      "behaviour name '" + b.name + "' is also the name of an atom");
    auto [it, fresh] = seen->emplace(b.name, &b);
    if (!fresh) {
      MDLE_THROW_UNLESS(SameBehaviour(*it->second, b), b.where.Field("name"),
                        "two different behaviours are named '" + b.name +
                            "' (a name stands for one behaviour)");
      return;  // same content, already checked
    }
  }
  for (const auto& item : b.items)
    if (!item.is_atom()) CollectNamed(*item.behaviour, seen, program);
}
}  // namespace

void CheckBehaviourNames(const Program& program) {
  std::map<std::string, const Behaviour*> seen;
  for (const auto& b : program.plan.behaviours) CollectNamed(b, &seen, program);
}


}  // namespace internal

namespace {

using internal::kMaxAtoms;
using internal::kMaxNesting;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

SourceLocation FileAt(const std::string& file, int line = 0, int column = 0) {
  SourceLocation at;
  at.file = file;
  at.line = line;
  at.column = column;
  return at;
}

template <typename J>
std::string TypeName(const J& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "a list";
  return "an object";
}

// Reads one mdle-plan/1 document; J is nlohmann::json or nlohmann::ordered_json
// (the latter keeps the alphabet in file order).
template <typename J>
class JsonReader {
 public:
  explicit JsonReader(const std::string& file) : root_(FileAt(file)) {}

  Program Read(const J& doc) {
    MDLE_THROW_UNLESS(doc.is_object(), root_,
                      "an mdle-plan/1 document is a JSON object, got " + TypeName(doc));
    CheckKeys(doc, root_,
              {"format", "model", "start", "lambda", "u_max", "uncertainty", "alphabet", "plan"});
    Program p;
    p.file = root_.file;

    const J& format = Require(doc, root_, "format");
    MDLE_THROW_UNLESS(format.is_string() && format.template get<std::string>() == "mdle-plan/1",
                      root_.Field("format"),
                      "expected \"mdle-plan/1\", got " +
                          (format.is_string() ? "\"" + format.template get<std::string>() + "\""
                                              : TypeName(format)));

    p.model = ReadModel(Require(doc, root_, "model"), root_.Field("model"));
    const Model& model = *p.model;
    const int n = model.num_states(), m = model.num_controls();

    p.start.assign(n, 0.0);
    if (const J* start = Find(doc, "start")) {
      const SourceLocation at = root_.Field("start");
      p.start = ReadNumbers(*start, at);
      MDLE_THROW_UNLESS(static_cast<int>(p.start.size()) == n, at,
                        "the " + model.name() + " has " + std::to_string(n) + " states (" +
                            Join(model.state_names()) + "), start has " +
                            std::to_string(p.start.size()));
    }
    if (const J* lambda = Find(doc, "lambda")) {
      const SourceLocation at = root_.Field("lambda");
      p.lambda = ReadNumber(*lambda, at);
      MDLE_THROW_UNLESS(p.lambda >= 0, at, "lambda must be >= 0 (seconds per atom)");
    }
    if (const J* u_max = Find(doc, "u_max")) {
      const SourceLocation at = root_.Field("u_max");
      p.u_max = ReadNumbers(*u_max, at);
      MDLE_THROW_UNLESS(static_cast<int>(p.u_max.size()) == m, at,
                        "the " + model.name() + " has " + std::to_string(m) + " controls (" +
                            Join(model.control_names()) + "), u_max has " +
                            std::to_string(p.u_max.size()));
      for (int i = 0; i < m; ++i)
        MDLE_THROW_UNLESS(p.u_max[i] > 0, at.Field("[" + std::to_string(i) + "]"),
                          "u_max entries must be positive");
    }

    if (const J* u = Find(doc, "uncertainty"))
      p.uncertainty = ReadUncertainty(*u, root_.Field("uncertainty"), model);

    slots_.emplace(model);
    ReadAlphabet(Require(doc, root_, "alphabet"), root_.Field("alphabet"), model, &p.alphabet);
    alphabet_ = &p.alphabet;
    ReadPlan(Require(doc, root_, "plan"), root_.Field("plan"), &p.plan);
    internal::CheckBehaviourNames(p);
    Validate(p);
    return p;
  }

 private:
  static std::string Join(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& s : names) out += (out.empty() ? "" : ", ") + s;
    return out;
  }

  static const J* Find(const J& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  const J& Require(const J& obj, const SourceLocation& at, const char* key) {
    const J* v = Find(obj, key);
    MDLE_THROW_UNLESS(v != nullptr, at.Field(key), std::string("missing required key '") + key + "'");
    return *v;
  }

  static void CheckKeys(const J& obj, const SourceLocation& at,
                        std::initializer_list<const char*> allowed) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (ok) continue;
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError(at.Field(it.key()),
                       "unknown key '" + it.key() + "' (allowed here: " + list + ")");
    }
  }

  static double ReadNumber(const J& v, const SourceLocation& at) {
    MDLE_THROW_UNLESS(v.is_number(), at, "expected a number, got " + TypeName(v));
    const double d = v.template get<double>();
    MDLE_THROW_UNLESS(std::isfinite(d), at, "expected a finite number");
    return d;
  }

  static std::vector<double> ReadNumbers(const J& v, const SourceLocation& at) {
    MDLE_THROW_UNLESS(v.is_array(), at, "expected a list of numbers, got " + TypeName(v));
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(ReadNumber(v[i], at.Field("[" + std::to_string(i) + "]")));
    return out;
  }

  // {"initial_box": [h1, ..., hn], "disturbance": {"CONTROL": bound, ...},
  // "sensor_error": e}, every key optional; the disturbance in model order.
  static Uncertainty ReadUncertainty(const J& v, const SourceLocation& at, const Model& model) {
    MDLE_THROW_UNLESS(v.is_object(), at,
                      "expected an object {\"initial_box\": [...], \"disturbance\": {...}, "
                      "\"sensor_error\": ...}, got " + TypeName(v));
    CheckKeys(v, at, {"initial_box", "disturbance", "sensor_error"});
    Uncertainty u;
    const int n = model.num_states();
    if (const J* box = Find(v, "initial_box")) {
      const SourceLocation bat = at.Field("initial_box");
      u.initial_box = ReadNumbers(*box, bat);
      MDLE_THROW_UNLESS(static_cast<int>(u.initial_box.size()) == n, bat,
                        "the " + model.name() + " has " + std::to_string(n) + " states (" +
                            Join(model.state_names()) + "), initial_box has " +
                            std::to_string(u.initial_box.size()));
      for (int i = 0; i < n; ++i)
        MDLE_THROW_UNLESS(u.initial_box[i] >= 0, bat.Field("[" + std::to_string(i) + "]"),
                          "initial_box half widths must be >= 0");
    }
    if (const J* d = Find(v, "disturbance")) {
      const SourceLocation dat = at.Field("disturbance");
      MDLE_THROW_UNLESS(d->is_object(), dat,
                        "expected an object {\"CONTROL\": bound, ...}, got " + TypeName(*d));
      const auto& controls = model.control_names();
      std::vector<std::optional<double>> bounds(controls.size());
      for (auto it = d->begin(); it != d->end(); ++it) {
        const SourceLocation kat = dat.Field(it.key());
        const auto c = std::find(controls.begin(), controls.end(), it.key());
        MDLE_THROW_UNLESS(c != controls.end(), kat,
                          "the " + model.name() + " has no control " + Quote(it.key()) +
                              " (it has: " + Join(controls) + ")");
        const double b = ReadNumber(it.value(), kat);
        MDLE_THROW_UNLESS(b >= 0, kat, "disturbance bounds must be >= 0");
        bounds[c - controls.begin()] = b;
      }
      for (std::size_t i = 0; i < controls.size(); ++i)
        if (bounds[i]) u.disturbance.emplace_back(controls[i], *bounds[i]);
    }
    if (const J* e = Find(v, "sensor_error")) {
      const SourceLocation eat = at.Field("sensor_error");
      u.sensor_error = ReadNumber(*e, eat);
      MDLE_THROW_UNLESS(*u.sensor_error >= 0, eat, "sensor_error must be >= 0");
    }
    return u;
  }

  std::shared_ptr<const Model> ReadModel(const J& v, const SourceLocation& at) {
    if (v.is_string()) return MakeModel(v.template get<std::string>(), {}, at);
    MDLE_THROW_UNLESS(v.is_object(), at,
                      "expected a model name or {\"name\": ..., parameters}, got " + TypeName(v));
    const J& name = Require(v, at, "name");
    MDLE_THROW_UNLESS(name.is_string(), at.Field("name"),
                      "expected a model name, got " + TypeName(name));
    if (Find(v, "state") || Find(v, "flow") || Find(v, "controls")) return ReadDeclaredModel(v, at);
    std::vector<std::pair<std::string, double>> params;
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (it.key() == "name") continue;
      params.emplace_back(it.key(), ReadNumber(it.value(), at.Field(it.key())));
    }
    return MakeModel(name.template get<std::string>(), params, at);
  }

  // {"name", "parameters": {...}, "state": [...], "controls": [...],
  //  "flow": {"x": "v * cos(theta)", ...}, "position": ["x", "y"], "heading": "theta"}
  std::shared_ptr<const Model> ReadDeclaredModel(const J& v, const SourceLocation& at) {
    CheckKeys(v, at, {"name", "parameters", "state", "controls", "flow", "position", "heading"});
    ModelDeclaration d;
    d.name = v["name"].template get<std::string>();
    d.where = at.Field("name");
    auto strings = [&](const char* key, std::vector<std::string>* out,
                       std::vector<SourceLocation>* where) {
      const SourceLocation kat = at.Field(key);
      const J& list = Require(v, at, key);
      MDLE_THROW_UNLESS(list.is_array(), kat, std::string("expected a list of names, got ") + TypeName(list));
      for (std::size_t i = 0; i < list.size(); ++i) {
        const SourceLocation iat = kat.Field("[" + std::to_string(i) + "]");
        MDLE_THROW_UNLESS(list[i].is_string(), iat, "expected a name, got " + TypeName(list[i]));
        out->push_back(list[i].template get<std::string>());
        if (where) where->push_back(iat);
      }
      return kat;
    };
    d.states_where = strings("state", &d.states, &d.state_where);
    d.controls_where = strings("controls", &d.controls, &d.control_where);
    if (const J* params = Find(v, "parameters")) {
      const SourceLocation pat = at.Field("parameters");
      MDLE_THROW_UNLESS(params->is_object(), pat,
                        "expected an object {\"NAME\": value}, got " + TypeName(*params));
      for (auto it = params->begin(); it != params->end(); ++it) {
        d.parameters.emplace_back(it.key(), ReadNumber(it.value(), pat.Field(it.key())));
        d.parameter_where.push_back(pat.Field(it.key()));
      }
    }
    const SourceLocation fat = at.Field("flow");
    const J& flow = Require(v, at, "flow");
    MDLE_THROW_UNLESS(flow.is_object(), fat,
                      "expected an object {\"STATE\": \"EXPR\"}, got " + TypeName(flow));
    for (auto it = flow.begin(); it != flow.end(); ++it)
      MDLE_THROW_UNLESS(std::find(d.states.begin(), d.states.end(), it.key()) != d.states.end(),
                        fat.Field(it.key()),
                        "'" + it.key() + "' is not a state of model " + d.name);
    for (std::size_t i = 0; i < d.states.size(); ++i) {
      const J* f = Find(flow, d.states[i].c_str());
      MDLE_THROW_UNLESS(f != nullptr, fat, "state '" + d.states[i] + "' has no flow");
      const SourceLocation sat = fat.Field(d.states[i]);
      if (f->is_number()) {
        d.flow.push_back(internal::FormatNumber(ReadNumber(*f, sat)));
      } else {
        MDLE_THROW_UNLESS(f->is_string(), sat, "expected an expression (a string), got " + TypeName(*f));
        d.flow.push_back(f->template get<std::string>());
      }
      d.flow_where.push_back(sat);
    }
    if (const J* pos = Find(v, "position")) {
      (void)pos;
      d.position_where = strings("position", &d.position, nullptr);
    }
    if (const J* h = Find(v, "heading")) {
      d.heading_where = at.Field("heading");
      MDLE_THROW_UNLESS(h->is_string(), d.heading_where, "expected a state name, got " + TypeName(*h));
      d.heading = h->template get<std::string>();
    }
    return std::make_shared<DeclaredModel>(std::move(d));
  }

  Expression ReadExpression(const J& v, const SourceLocation& at) {
    std::string text;
    if (v.is_string()) {
      text = v.template get<std::string>();
    } else if (v.is_number()) {
      text = internal::FormatNumber(ReadNumber(v, at));
    } else {
      throw InputError(at, "expected an expression (a string), got " + TypeName(v));
    }
    return Expression::Parse(text, slots_->table, at);
  }

  std::optional<Expression> ReadInterrupt(const J* v, const SourceLocation& at) {
    if (v == nullptr || v->is_null()) return std::nullopt;
    return ReadExpression(*v, at);
  }

  static double ReadTimer(const J& v, const SourceLocation& at) {
    const double T = ReadNumber(v, at);
    MDLE_THROW_UNLESS(T > 0, at, "T must be a positive number of seconds");
    return T;
  }

  void ReadAlphabet(const J& v, const SourceLocation& at, const Model& model, Alphabet* out) {
    MDLE_THROW_UNLESS(v.is_object(), at,
                      "expected an object {\"NAME\": {\"u\": [...], \"T\": ...}}, got " + TypeName(v));
    MDLE_THROW_UNLESS(!v.empty(), at, "the alphabet is empty");
    const int m = model.num_controls();
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string& name = it.key();
      const SourceLocation where = at.Field(name);
      MDLE_THROW_UNLESS(internal::IsValidName(name), where,
                        "atom name " + Quote(name) +
                            " must be letters, digits and '_' (not starting with a digit) and "
                            "not a reserved word");
      const J& def = it.value();
      MDLE_THROW_UNLESS(def.is_object(), where,
                        "expected an atom {\"u\": [...], \"interrupt\": ..., \"T\": ...}, got " +
                            TypeName(def));
      CheckKeys(def, where, {"u", "interrupt", "T"});
      Atom atom;
      atom.name = name;
      atom.where = where;
      const J& u = Require(def, where, "u");
      const SourceLocation uat = where.Field("u");
      MDLE_THROW_UNLESS(u.is_array(), uat, "expected a list of control expressions, got " + TypeName(u));
      MDLE_THROW_UNLESS(static_cast<int>(u.size()) == m, uat,
                        "the " + model.name() + " takes " + std::to_string(m) + " controls (" +
                            Join(model.control_names()) + "), got " + std::to_string(u.size()));
      for (int i = 0; i < m; ++i)
        atom.u.push_back(ReadExpression(u[i], uat.Field("[" + std::to_string(i) + "]")));
      atom.interrupt = ReadInterrupt(Find(def, "interrupt"), where.Field("interrupt"));
      atom.T = ReadTimer(Require(def, where, "T"), where.Field("T"));
      out->Add(std::move(atom));
    }
  }

  void ReadPlan(const J& v, const SourceLocation& at, Plan* plan) {
    const J* list = &v;
    SourceLocation items_at = at;
    if (v.is_object()) {
      CheckKeys(v, at, {"items", "interrupt", "T"});
      items_at = at.Field("items");
      list = &Require(v, at, "items");
      plan->interrupt = ReadInterrupt(Find(v, "interrupt"), at.Field("interrupt"));
      if (const J* T = Find(v, "T")) plan->T = ReadTimer(*T, at.Field("T"));
    }
    MDLE_THROW_UNLESS(list->is_array(), items_at,
                      "expected a list of behaviours (or {\"items\": [...], \"interrupt\": ..., "
                      "\"T\": ...}), got " + TypeName(*list));
    MDLE_THROW_UNLESS(!list->empty(), items_at, "the plan is empty");
    for (std::size_t i = 0; i < list->size(); ++i)
      plan->behaviours.push_back(
          ReadBehaviour((*list)[i], items_at.Field("[" + std::to_string(i) + "]"), 1));
  }

  Behaviour ReadBehaviour(const J& v, const SourceLocation& at, int depth) {
    MDLE_THROW_UNLESS(depth <= kMaxNesting, at,
                      "behaviours nested deeper than " + std::to_string(kMaxNesting));
    Behaviour b;
    b.where = at;
    const J* list = &v;
    SourceLocation items_at = at;
    if (v.is_object()) {
      CheckKeys(v, at, {"name", "items", "interrupt", "T"});
      items_at = at.Field("items");
      list = &Require(v, at, "items");
      b.interrupt = ReadInterrupt(Find(v, "interrupt"), at.Field("interrupt"));
      if (const J* T = Find(v, "T")) b.T = ReadTimer(*T, at.Field("T"));
      if (const J* name = Find(v, "name")) {
        MDLE_THROW_UNLESS(name->is_string(), at.Field("name"),
                          "expected a behaviour name, got " + TypeName(*name));
        b.name = name->template get<std::string>();
      }
    }
    MDLE_THROW_UNLESS(list->is_array(), items_at,
                      "a behaviour is a list of items or {\"items\": [...], \"interrupt\": ..., "
                      "\"T\": ...}, got " + TypeName(*list));
    MDLE_THROW_UNLESS(!list->empty(), items_at, "empty behaviour");
    for (std::size_t i = 0; i < list->size(); ++i) {
      const J& item = (*list)[i];
      const SourceLocation iat = items_at.Field("[" + std::to_string(i) + "]");
      BehaviourItem out;
      if (item.is_object() && item.contains("atom")) {
        out.atom = ReadScaledAtom(item, iat);
      } else if (item.is_array() || item.is_object()) {
        MDLE_THROW_UNLESS(item.is_array() || item.contains("items"), iat,
                          "an item is {\"atom\": NAME, \"alpha\": a, \"beta\": b} or a nested "
                          "behaviour (a list, or an object with \"items\")");
        out.behaviour = std::make_shared<Behaviour>(ReadBehaviour(item, iat, depth + 1));
      } else {
        throw InputError(iat, "an item is {\"atom\": NAME, \"alpha\": a, \"beta\": b} or a nested "
                              "behaviour, got " + TypeName(item));
      }
      b.items.push_back(std::move(out));
    }
    return b;
  }

  ScaledAtom ReadScaledAtom(const J& v, const SourceLocation& at) {
    CheckKeys(v, at, {"atom", "alpha", "beta"});
    MDLE_THROW_UNLESS(++atoms_ <= kMaxAtoms, at,
                      "more than " + std::to_string(kMaxAtoms) + " atoms in the plan");
    ScaledAtom s;
    s.where = at;
    const J& name = v["atom"];
    MDLE_THROW_UNLESS(name.is_string(), at.Field("atom"), "expected an atom name, got " + TypeName(name));
    const std::string n = name.template get<std::string>();
    s.atom = alphabet_->Find(n);
    if (s.atom < 0) {
      std::string known;
      for (int i = 0; i < alphabet_->size() && i < 20; ++i)
        known += (known.empty() ? "" : ", ") + (*alphabet_)[i].name;
      if (alphabet_->size() > 20) known += ", ...";
      throw InputError(at.Field("atom"), "unknown atom " + Quote(n) + " (alphabet: " + known + ")");
    }
    if (const J* a = Find(v, "alpha")) s.alpha = ReadNumber(*a, at.Field("alpha"));
    if (const J* b = Find(v, "beta")) {
      s.beta = ReadNumber(*b, at.Field("beta"));
      MDLE_THROW_UNLESS(s.beta > 0, at.Field("beta"), "beta must be positive");
    }
    return s;
  }

  SourceLocation root_;
  std::optional<PlanSlots> slots_;
  const Alphabet* alphabet_ = nullptr;
  std::int64_t atoms_ = 0;
};

// A number as JSON: integral values as integers, -0 kept as a double.
nlohmann::ordered_json Num(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15 && !(v == 0 && std::signbit(v)))
    return static_cast<std::int64_t>(v);
  return v;
}

nlohmann::ordered_json BehaviourToJson(const Behaviour& b, const Alphabet& alphabet) {
  nlohmann::ordered_json items = nlohmann::ordered_json::array();
  for (const auto& item : b.items) {
    if (item.is_atom()) {
      nlohmann::ordered_json a;
      a["atom"] = alphabet[item.atom.atom].name;
      if (item.atom.alpha != 1.0) a["alpha"] = Num(item.atom.alpha);
      if (item.atom.beta != 1.0) a["beta"] = Num(item.atom.beta);
      items.push_back(std::move(a));
    } else {
      items.push_back(BehaviourToJson(*item.behaviour, alphabet));
    }
  }
  if (b.name.empty() && !b.interrupt && !b.T) return items;
  nlohmann::ordered_json out;
  if (!b.name.empty()) out["name"] = b.name;
  out["items"] = std::move(items);
  if (b.interrupt) out["interrupt"] = b.interrupt->ToString();
  if (b.T) out["T"] = Num(*b.T);
  return out;
}

// Finds the first key that appears twice in one object (nlohmann keeps one
// of them silently), by a SAX pass: nlohmann's callback parser is far slower.
class DuplicateKeyFinder : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit DuplicateKeyFinder(const std::string& file) : file_(file) {}
  std::optional<SourceLocation> duplicate;
  std::string duplicate_key;

  bool null() override { return Element(); }
  bool boolean(bool) override { return Element(); }
  bool number_integer(number_integer_t) override { return Element(); }
  bool number_unsigned(number_unsigned_t) override { return Element(); }
  bool number_float(number_float_t, const string_t&) override { return Element(); }
  bool string(string_t&) override { return Element(); }
  bool binary(binary_t&) override { return Element(); }
  bool start_object(std::size_t) override { return Push(false); }
  bool start_array(std::size_t) override { return Push(true); }
  bool end_object() override { return Pop(); }
  bool end_array() override { return Pop(); }
  bool key(string_t& key) override {
    Frame& f = stack_.back();
    if (!f.keys.insert(key).second) {
      SourceLocation at = FileAt(file_);
      for (std::size_t i = 0; i + 1 < stack_.size(); ++i)
        at = at.Field(stack_[i].array ? "[" + std::to_string(stack_[i].index) + "]" : stack_[i].key);
      duplicate = at.Field(key);
      duplicate_key = key;
      return false;
    }
    f.key = key;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::json::exception&) override {
    return false;
  }

 private:
  struct Frame {
    bool array = false;
    std::set<std::string> keys;
    std::string key;
    long index = -1;
  };
  bool Element() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
    return true;
  }
  bool Push(bool array) {
    Element();
    Frame f;
    f.array = array;
    stack_.push_back(std::move(f));
    return true;
  }
  bool Pop() {
    stack_.pop_back();
    return true;
  }
  std::string file_;
  std::vector<Frame> stack_;
};

template <typename J>
J ParseJsonImpl(std::string_view text, const std::string& file) {
  J doc;
  try {
    doc = J::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based offset of the last character read.
    std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
    at = std::min(at, text.size());
    SourceLocation where = FileAt(file, 1, 1);
    for (std::size_t i = 0; i < at; ++i) {
      if (text[i] == '\n') {
        ++where.line;
        where.column = 1;
      } else {
        ++where.column;
      }
    }
    std::string message = e.what();
    if (auto p = message.find("parse error"); p != std::string::npos) {
      if (auto c = message.find(": ", p); c != std::string::npos) message = message.substr(c + 2);
    }
    throw InputError(where, "malformed JSON: " + message);
  } catch (const nlohmann::json::exception& e) {
    std::string message = e.what();
    if (auto p = message.find("] "); p != std::string::npos) message = message.substr(p + 2);
    throw InputError(FileAt(file), "malformed JSON: " + message);
  }
  DuplicateKeyFinder finder(file);
  nlohmann::json::sax_parse(text.begin(), text.end(), &finder);
  if (finder.duplicate)
    throw InputError(*finder.duplicate, "key '" + finder.duplicate_key + "' appears twice");
  return doc;
}

}  // namespace

Program ProgramFromJson(const nlohmann::json& doc, const std::string& file) {
  return JsonReader<nlohmann::json>(file).Read(doc);
}

Program ProgramFromJson(const nlohmann::ordered_json& doc, const std::string& file) {
  return JsonReader<nlohmann::ordered_json>(file).Read(doc);
}

nlohmann::ordered_json ProgramToJson(const Program& program) {
  MDLE_DEMAND(program.model != nullptr);
  nlohmann::ordered_json out;
  out["format"] = "mdle-plan/1";
  const auto params = program.model->parameters();
  if (const auto* d = dynamic_cast<const DeclaredModel*>(program.model.get())) {
    const ModelDeclaration& decl = d->declaration();
    nlohmann::ordered_json m;
    m["name"] = decl.name;
    if (!params.empty()) {
      nlohmann::ordered_json pj = nlohmann::ordered_json::object();
      for (const auto& [key, value] : params) pj[key] = Num(value);
      m["parameters"] = std::move(pj);
    }
    m["state"] = decl.states;
    m["controls"] = decl.controls;
    nlohmann::ordered_json flow = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < decl.states.size(); ++i) flow[decl.states[i]] = d->written_flow()[i].ToString();
    m["flow"] = std::move(flow);
    if (!decl.position.empty()) m["position"] = decl.position;
    if (!decl.heading.empty()) m["heading"] = decl.heading;
    out["model"] = std::move(m);
  } else if (params.empty()) {
    out["model"] = program.model->name();
  } else {
    nlohmann::ordered_json m;
    m["name"] = program.model->name();
    for (const auto& [key, value] : params) m[key] = Num(value);
    out["model"] = std::move(m);
  }
  nlohmann::ordered_json start = nlohmann::ordered_json::array();
  for (double v : program.start) start.push_back(Num(v));
  out["start"] = std::move(start);
  out["lambda"] = Num(program.lambda);
  if (!program.u_max.empty()) {
    nlohmann::ordered_json u_max = nlohmann::ordered_json::array();
    for (double v : program.u_max) u_max.push_back(Num(v));
    out["u_max"] = std::move(u_max);
  }
  if (program.uncertainty) {
    const Uncertainty& u = *program.uncertainty;
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    if (!u.initial_box.empty()) {
      nlohmann::ordered_json box = nlohmann::ordered_json::array();
      for (double v : u.initial_box) box.push_back(Num(v));
      j["initial_box"] = std::move(box);
    }
    if (!u.disturbance.empty()) {
      nlohmann::ordered_json d = nlohmann::ordered_json::object();
      for (const auto& [name, bound] : u.disturbance) d[name] = Num(bound);
      j["disturbance"] = std::move(d);
    }
    if (u.sensor_error) j["sensor_error"] = Num(*u.sensor_error);
    out["uncertainty"] = std::move(j);
  }
  nlohmann::ordered_json alphabet = nlohmann::ordered_json::object();
  for (const Atom& atom : program.alphabet.atoms()) {
    nlohmann::ordered_json a;
    nlohmann::ordered_json u = nlohmann::ordered_json::array();
    for (const auto& e : atom.u) u.push_back(e.ToString());
    a["u"] = std::move(u);
    a["interrupt"] = atom.interrupt ? nlohmann::ordered_json(atom.interrupt->ToString())
                                    : nlohmann::ordered_json(nullptr);
    a["T"] = Num(atom.T);
    alphabet[atom.name] = std::move(a);
  }
  out["alphabet"] = std::move(alphabet);
  nlohmann::ordered_json behaviours = nlohmann::ordered_json::array();
  for (const auto& b : program.plan.behaviours)
    behaviours.push_back(BehaviourToJson(b, program.alphabet));
  if (program.plan.interrupt || program.plan.T) {
    nlohmann::ordered_json plan;
    plan["items"] = std::move(behaviours);
    if (program.plan.interrupt) plan["interrupt"] = program.plan.interrupt->ToString();
    if (program.plan.T) plan["T"] = Num(*program.plan.T);
    out["plan"] = std::move(plan);
  } else {
    out["plan"] = std::move(behaviours);
  }
  return out;
}

namespace {
// One line, with a space after ',' and ':'.
void Flat(const nlohmann::ordered_json& j, std::string* out) {
  if (!j.is_structured()) {
    *out += j.dump();
    return;
  }
  *out += j.is_array() ? '[' : '{';
  bool first = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!first) *out += ", ";
    first = false;
    if (j.is_object()) *out += nlohmann::ordered_json(it.key()).dump() + ": ";
    Flat(it.value(), out);
  }
  *out += j.is_array() ? ']' : '}';
}

// Pretty JSON: a value goes on one line when it fits, else one entry a line.
void Pretty(const nlohmann::ordered_json& j, int used, int indent, std::string* out) {
  std::string flat;
  Flat(j, &flat);
  if (!j.is_structured() || j.empty() || used + flat.size() <= 96) {
    *out += flat;
    return;
  }
  const std::string pad(indent + 2, ' ');
  *out += j.is_array() ? "[\n" : "{\n";
  bool first = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!first) *out += ",\n";
    first = false;
    *out += pad;
    int at = indent + 2;
    if (j.is_object()) {
      const std::string key = nlohmann::ordered_json(it.key()).dump() + ": ";
      *out += key;
      at += static_cast<int>(key.size());
    }
    Pretty(it.value(), at, indent + 2, out);
  }
  *out += '\n' + std::string(indent, ' ') + (j.is_array() ? "]" : "}");
}
}  // namespace

std::string FormatProgramJson(const Program& program) {
  std::string out;
  Pretty(ProgramToJson(program), 0, 0, &out);
  out += '\n';
  return out;
}

Program ParseProgramJson(std::string_view text, const std::string& file) {
  return ProgramFromJson(ParseJsonImpl<nlohmann::ordered_json>(text, file), file);
}

nlohmann::json ParseJsonText(std::string_view text, const std::string& file) {
  return ParseJsonImpl<nlohmann::json>(text, file);
}

nlohmann::ordered_json ParseOrderedJsonText(std::string_view text, const std::string& file) {
  return ParseJsonImpl<nlohmann::ordered_json>(text, file);
}

bool LooksLikeJson(std::string_view text) {
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
    return c == '{';
  }
  return false;
}

Program LoadProgram(const std::string& path) {
  const std::string text = ReadInputFile(path);
  return LooksLikeJson(text) ? ParseProgramJson(text, path) : ParseProgramText(text, path);
}

}  // namespace mdle::automata
