// The `.mdle` text language (docs/LANGUAGE.md): parser and canonical printer.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "automata/input_file.h"
#include "automata/language.h"
#include "automata/plan_io.h"

namespace mdle::automata {

namespace {

using internal::FormatNumber;
using internal::kMaxAtoms;
using internal::kMaxNesting;

bool IsNameStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool IsNameChar(char c) { return IsNameStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& s : names) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// ---------------------------------------------------------------------------
// Syntax tree of behaviours, resolved against the alphabet once all is read.

struct SynBlock;

struct SynItem {
  std::size_t pos = 0;
  std::string name;  // a reference (atom or behaviour); empty for a block
  bool has_args = false;
  double alpha = 1.0, beta = 1.0;
  std::shared_ptr<SynBlock> block;
};

struct SynBlock {
  std::size_t pos = 0;
  std::string name;  // a named behaviour's name
  std::vector<SynItem> items;
  std::optional<Expression> interrupt;
  std::optional<double> T;
};

struct NamedDef {
  std::shared_ptr<SynBlock> block;
  int state = 0;  // 0 not built, 1 being built, 2 built
  std::shared_ptr<Behaviour> built;
  int height = 0;
  std::int64_t atoms = 0;
  bool used = false;
};

struct TupleEntry {
  std::size_t pos = 0;  // of the value
  std::string name;     // "" when positional
  std::size_t name_pos = 0;
  std::size_t begin = 0, end = 0;  // the value's text
};

class TextParser {
 public:
  TextParser(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {
    line_starts_.push_back(0);
    for (std::size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }

  Program Parse() {
    Program p;
    p.file = file_;
    SkipSpace();
    if (AtEnd()) Fail(pos_, "empty program: expected 'model NAME' (e.g. 'model unicycle')");
    ParseModel(&p);
    std::optional<std::size_t> start_at, lambda_at, u_max_at, uncertainty_at, plan_at;
    std::shared_ptr<SynBlock> plan;
    for (;;) {
      SkipSpace();
      if (AtEnd()) break;
      const std::size_t at = pos_;
      if (!IsNameStart(text_[pos_])) Fail(pos_, "expected a statement (atom, behaviour, plan, ...), got '" + std::string(1, text_[pos_]) + "'");
      const std::string word = ReadWord();
      auto once = [&](std::optional<std::size_t>* seen) {
        if (*seen) Fail(at, "'" + word + "' given twice (first at " + Where(**seen) + ")");
        *seen = at;
      };
      if (word == "start") {
        once(&start_at);
        AcceptEquals();
        p.start = ReadConstantTuple(p.model->state_names(), "state", "start");
      } else if (word == "lambda") {
        once(&lambda_at);
        AcceptEquals();
        const std::size_t vpos = SkippedPos();
        p.lambda = ReadConstant("lambda");
        if (!(p.lambda >= 0)) Fail(vpos, "lambda must be >= 0 (seconds per atom)");
      } else if (word == "u_max") {
        once(&u_max_at);
        AcceptEquals();
        const std::size_t vpos = SkippedPos();
        p.u_max = ReadConstantTuple(p.model->control_names(), "control", "u_max");
        for (double v : p.u_max)
          if (!(v > 0)) Fail(vpos, "u_max entries must be positive");
      } else if (word == "uncertainty") {
        once(&uncertainty_at);
        p.uncertainty = ParseUncertainty(*p.model);
      } else if (word == "atom") {
        ParseAtom(&p);
      } else if (word == "behaviour" || word == "behavior") {
        ParseNamedBehaviour(p);
      } else if (word == "plan") {
        once(&plan_at);
        plan = std::make_shared<SynBlock>();
        plan->pos = at;
        ParseModifiers(plan.get(), /*timer_required=*/false);
        ParseBlockBody(plan.get(), 0);
        ParseModifiers(plan.get(), false);
      } else if (word == "model") {
        Fail(at, "'model' given twice");
      } else {
        Fail(at, "unknown statement '" + word +
                     "' (expected model, start, lambda, u_max, uncertainty, atom, behaviour or plan)");
      }
    }
    if (!plan) Fail(text_.size(), "missing 'plan { ... }'");
    if (p.start.empty()) p.start.assign(p.model->num_states(), 0.0);
    Resolve(plan, &p);
    internal::CheckBehaviourNames(p);
    Validate(p);
    return p;
  }

 private:
  // --- positions and errors ---------------------------------------------
  SourceLocation At(std::size_t pos) const {
    pos = std::min(pos, text_.size());
    const auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), pos);
    const std::size_t line = static_cast<std::size_t>(it - line_starts_.begin());
    SourceLocation at;
    at.file = file_;
    at.line = static_cast<int>(line);
    at.column = static_cast<int>(pos - line_starts_[line - 1]) + 1;
    return at;
  }
  std::string Where(std::size_t pos) const {
    const SourceLocation at = At(pos);
    return std::to_string(at.line) + ":" + std::to_string(at.column);
  }
  [[noreturn]] void Fail(std::size_t pos, const std::string& message) const {
    throw InputError(At(pos), message);
  }

  // --- lexical ------------------------------------------------------------
  bool AtEnd() const { return pos_ >= text_.size(); }
  char Next(std::size_t k = 1) const { return pos_ + k < text_.size() ? text_[pos_ + k] : '\0'; }

  void SkipSpace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
        ++pos_;
      } else if (c == '#' || (c == '/' && Next() == '/')) {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }
  std::size_t SkippedPos() {
    SkipSpace();
    return pos_;
  }
  char Peek() {
    SkipSpace();
    return AtEnd() ? '\0' : text_[pos_];
  }
  bool Accept(char c) {
    if (Peek() != c) return false;
    ++pos_;
    return true;
  }
  void Expect(char c, const std::string& context) {
    if (Accept(c)) return;
    Fail(pos_, "expected '" + std::string(1, c) + "' " + context + Found());
  }
  // "=" but not "=="
  bool AcceptEquals() {
    if (Peek() == '=' && Next() != '=') {
      ++pos_;
      return true;
    }
    return false;
  }
  std::string Found() const {
    if (AtEnd()) return ", found the end of the file";
    if (IsNameStart(text_[pos_])) {
      std::size_t e = pos_;
      while (e < text_.size() && IsNameChar(text_[e])) ++e;
      return ", found '" + std::string(text_.substr(pos_, e - pos_)) + "'";
    }
    return ", found '" + std::string(1, text_[pos_]) + "'";
  }
  // Reads a word at pos_ (caller checked IsNameStart).
  std::string ReadWord() {
    const std::size_t b = pos_;
    while (pos_ < text_.size() && IsNameChar(text_[pos_])) ++pos_;
    return std::string(text_.substr(b, pos_ - b));
  }
  bool PeekWord(std::string_view w) {
    SkipSpace();
    if (text_.substr(pos_, w.size()) != w) return false;
    const std::size_t e = pos_ + w.size();
    return e >= text_.size() || !IsNameChar(text_[e]);
  }
  std::string ReadName(const std::string& what) {
    SkipSpace();
    if (AtEnd() || !IsNameStart(text_[pos_])) Fail(pos_, "expected " + what + Found());
    const std::size_t start = pos_;
    std::string name = ReadWord();
    // The JSON form accepts the same names (internal::IsValidName), so conversions stay lossless.
    if (name.size() > 200) Fail(start, "a name is at most 200 characters, this one has " + std::to_string(name.size()));
    return name;
  }

  // --- expressions -------------------------------------------------------
  // Skips a balanced "( ... )" starting at pos_ (comments inside skipped).
  void SkipBalanced() {
    const std::size_t open = pos_;
    int depth = 0;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '#' || (c == '/' && Next() == '/')) {
        SkipSpace();
        continue;
      }
      ++pos_;
      if (c == '(') ++depth;
      if (c == ')' && --depth == 0) return;
    }
    Fail(open, "unclosed '('");
  }

  // The extent of an expression from pos_: operands and binary operators
  // alternating; it ends where an operand is followed by anything but an
  // operator (so `until x > 2 for 5` stops before `for`).
  std::pair<std::size_t, std::size_t> ScanExpression() {
    SkipSpace();
    const std::size_t begin = pos_;
    std::size_t end = pos_;
    bool want_operand = true;
    for (;;) {
      SkipSpace();
      if (AtEnd()) break;
      const char c = text_[pos_];
      if (want_operand) {
        if (c == '-' || c == '+' || (c == '!' && Next() != '=')) {
          ++pos_;
        } else if (c == '(') {
          SkipBalanced();
          want_operand = false;
        } else if (IsDigit(c) || c == '.') {
          while (pos_ < text_.size() && (IsDigit(text_[pos_]) || text_[pos_] == '.')) ++pos_;
          if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
            std::size_t p = pos_ + 1;
            if (p < text_.size() && (text_[p] == '+' || text_[p] == '-')) ++p;
            if (p < text_.size() && IsDigit(text_[p])) {
              pos_ = p;
              while (pos_ < text_.size() && IsDigit(text_[pos_])) ++pos_;
            }
          }
          want_operand = false;
        } else if (IsNameStart(c)) {
          const std::size_t b = pos_;
          const std::string word = ReadWord();
          if (word == "for" || word == "until" || word == "atom" || word == "behaviour" ||
              word == "behavior" || word == "plan") {
            pos_ = b;
            break;
          }
          const std::size_t after = pos_;
          if (Peek() == '(') {
            SkipBalanced();
          } else {
            pos_ = after;
          }
          want_operand = false;
        } else {
          break;
        }
      } else {
        static constexpr std::string_view kOps[] = {"**", "<=", ">=", "==", "!=", "&&", "||",
                                                    "+",  "-",  "*",  "/",  "^",  "<",  ">"};
        std::size_t len = 0;
        for (std::string_view op : kOps) {
          if (text_.substr(pos_, op.size()) == op) {
            len = op.size();
            break;
          }
        }
        // "//" starts a comment, not a division.
        if (len == 0 || (c == '/' && Next() == '/')) break;
        pos_ += len;
        want_operand = true;
      }
      end = pos_;
    }
    pos_ = end;
    return {begin, end};
  }

  Expression ParseSpan(std::size_t begin, std::size_t end, const VariableTable& table) const {
    std::string text(text_.substr(begin, end - begin));
    // Blank out comments inside the expression, keeping offsets.
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '#' || (text[i] == '/' && i + 1 < text.size() && text[i + 1] == '/')) {
        while (i < text.size() && text[i] != '\n') text[i++] = ' ';
      }
    }
    return Expression::Parse(text, table, At(begin));
  }

  Expression ReadExpression() {
    const auto [b, e] = ScanExpression();
    return ParseSpan(b, e, slots_->table);
  }

  double ConstantOf(std::size_t begin, std::size_t end, const std::string& what) const {
    static const VariableTable kNone;
    const Expression e = ParseSpan(begin, end, kNone);
    const double v = e.Evaluate<double>(std::span<const double>());
    if (!std::isfinite(v)) Fail(begin, what + " must be a finite number");
    return v;
  }

  double ReadConstant(const std::string& what) {
    const auto [b, e] = ScanExpression();
    return ConstantOf(b, e, what);
  }

  // "(" [NAME "="] value { "," [NAME "="] value } ")"
  std::vector<TupleEntry> ReadTuple(const std::string& context) {
    Expect('(', context);
    std::vector<TupleEntry> out;
    if (Accept(')')) return out;
    for (;;) {
      TupleEntry t;
      SkipSpace();
      if (!AtEnd() && IsNameStart(text_[pos_])) {
        const std::size_t save = pos_;
        const std::string name = ReadWord();
        if (AcceptEquals()) {
          t.name = name;
          t.name_pos = save;
        } else {
          pos_ = save;
        }
      }
      const auto [b, e] = ScanExpression();
      t.pos = b;
      t.begin = b;
      t.end = e;
      out.push_back(t);
      if (Accept(',')) continue;
      if (Accept(')')) break;
      Fail(pos_, "expected ',' or ')' " + context + Found());
    }
    return out;
  }

  // Puts named entries in `names` order; all named or all positional.
  std::vector<TupleEntry> Arrange(const std::vector<TupleEntry>& entries,
                                  const std::vector<std::string>& names, std::size_t open,
                                  const std::string& what, const std::string& owner) const {
    const std::string model = "the " + model_name_;
    bool any_named = false;
    for (const auto& t : entries) any_named = any_named || !t.name.empty();
    if (!any_named) {
      if (entries.size() != names.size())
        Fail(open, model + " has " + std::to_string(names.size()) + " " + what + "s (" +
                       Join(names) + "), " + owner + " has " + std::to_string(entries.size()));
      return entries;
    }
    std::vector<std::optional<TupleEntry>> slots(names.size());
    for (const auto& t : entries) {
      if (t.name.empty()) Fail(t.pos, "name every " + what + " or none (e.g. " + names[0] + " = ...)");
      const auto it = std::find(names.begin(), names.end(), t.name);
      if (it == names.end())
        Fail(t.name_pos, model + " has no " + what + " '" + t.name + "' (it has: " + Join(names) + ")");
      auto& slot = slots[it - names.begin()];
      if (slot) Fail(t.name_pos, what + " '" + t.name + "' given twice");
      slot = t;
    }
    std::vector<TupleEntry> out;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!slots[i]) Fail(open, owner + " lacks " + what + " '" + names[i] + "'");
      out.push_back(*slots[i]);
    }
    return out;
  }

  std::vector<double> ReadConstantTuple(const std::vector<std::string>& names,
                                        const std::string& what, const std::string& owner) {
    const std::size_t open = SkippedPos();
    const auto entries = Arrange(ReadTuple("after '" + owner + "'"), names, open, what, owner);
    std::vector<double> out;
    for (std::size_t i = 0; i < entries.size(); ++i)
      out.push_back(ConstantOf(entries[i].begin, entries[i].end, owner + " " + names[i]));
    return out;
  }

  // --- statements ----------------------------------------------------------
 public:
  // A model file: one model statement and nothing else.
  std::shared_ptr<const Model> ParseModelFile() {
    SkipSpace();
    if (AtEnd()) Fail(pos_, "empty model file: expected 'model NAME { ... }'");
    auto model = ReadModelStatement();
    SkipSpace();
    if (!AtEnd())
      Fail(pos_, "a model file holds one model declaration and nothing else" + Found());
    return model;
  }
  // Whether the text is a model statement alone (what `mdle check` reads as a model file).
  bool IsModelAlone() {
    SkipSpace();
    if (AtEnd() || !PeekWord("model")) return false;
    ReadModelStatement();
    SkipSpace();
    return AtEnd();
  }
  void SetLoading(std::vector<std::string> loading) { loading_ = std::move(loading); }

 private:
  void ParseModel(Program* p) {
    p->model = ReadModelStatement();
    slots_.emplace(*p->model);
  }

  // "model" NAME ["(" params ")"] ["{" body "}" | "from" STRING]
  std::shared_ptr<const Model> ReadModelStatement() {
    const std::size_t at = pos_;
    if (!PeekWord("model"))
      Fail(at, "a program starts with 'model NAME' (e.g. 'model unicycle' or 'model car(wheelbase = 0.5)')");
    pos_ += 5;
    const std::size_t name_at = SkippedPos();
    model_name_ = ReadName("a model name (unicycle, car, or one declared with '{ ... }' or imported with 'from')");
    std::vector<std::pair<std::string, double>> params;
    std::vector<std::size_t> param_at;
    std::vector<SourceLocation> param_where;
    if (Peek() == '(') {
      for (const auto& t : ReadTuple("after the model name")) {
        if (t.name.empty()) Fail(t.pos, "model parameters are named, e.g. 'car(wheelbase = 0.5)'");
        for (const auto& [k, v] : params)
          if (k == t.name) Fail(t.name_pos, "parameter '" + t.name + "' given twice");
        params.emplace_back(t.name, ConstantOf(t.begin, t.end, t.name));
        param_at.push_back(t.name_pos);
        param_where.push_back(At(t.name_pos));
      }
    }
    if (Peek() == '{') return ReadModelBody(name_at, params, param_where);
    if (PeekWord("from")) {
      pos_ += 4;
      const std::size_t path_at = SkippedPos();
      const std::string path = ReadString("a model file name in double quotes");
      auto imported = ImportModel(path, path_at);
      if (imported->name() != model_name_)
        Fail(name_at, "'" + path + "' declares model '" + imported->name() + "', not '" + model_name_ + "'");
      if (params.empty()) return imported;
      return static_cast<const DeclaredModel&>(*imported).WithParameters(params, param_where);
    }
    try {
      return MakeModel(model_name_, params, At(name_at));
    } catch (const InputError& e) {
      // Point at the parameter when MakeModel names one.
      for (std::size_t i = 0; i < params.size(); ++i)
        if (e.where().field == params[i].first) throw InputError(At(param_at[i]), e.message());
      if (model_name_ != "unicycle" && model_name_ != "car")
        throw InputError(At(name_at), "unknown model '" + model_name_ +
                                          "' (built in: unicycle, car; declare one with 'model " +
                                          model_name_ + " { ... }' or import it with 'model " +
                                          model_name_ + " from \"FILE.mdle\"')");
      throw InputError(At(name_at), e.message());
    }
  }

  std::string ReadString(const std::string& what) {
    SkipSpace();
    if (AtEnd() || text_[pos_] != '"') Fail(pos_, "expected " + what + Found());
    const std::size_t open = pos_++;
    const std::size_t b = pos_;
    while (pos_ < text_.size() && text_[pos_] != '"' && text_[pos_] != '\n') ++pos_;
    if (pos_ >= text_.size() || text_[pos_] != '"') Fail(open, "unclosed '\"'");
    std::string s(text_.substr(b, pos_ - b));
    ++pos_;
    if (s.empty()) Fail(open, "empty file name");
    return s;
  }

  std::shared_ptr<const Model> ImportModel(const std::string& path, std::size_t path_at) {
    namespace fs = std::filesystem;
    fs::path p(path);
    if (p.is_relative()) {
      const fs::path dir = fs::path(file_).parent_path();
      p = dir / p;
    }
    std::error_code ec;
    const fs::path canon = fs::weakly_canonical(p, ec);
    const std::string key = ec ? p.lexically_normal().string() : canon.string();
    for (const auto& l : loading_)
      if (l == key) Fail(path_at, "model file '" + path + "' includes itself");
    if (loading_.size() > 32) Fail(path_at, "model files nested deeper than 32");
    if (!fs::exists(p, ec)) Fail(path_at, "model file '" + p.string() + "' does not exist");
    std::string text;
    try {
      text = ReadInputFile(p.string());
    } catch (const InputError& e) {
      Fail(path_at, e.what());
    }
    TextParser inner(text, p.string());
    auto loading = loading_;
    loading.push_back(key);
    inner.SetLoading(std::move(loading));
    return inner.ParseModelFile();
  }

  std::string SpanText(std::size_t begin, std::size_t end) const {
    std::string text(text_.substr(begin, end - begin));
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '#' || (text[i] == '/' && i + 1 < text.size() && text[i + 1] == '/')) {
        while (i < text.size() && text[i] != '\n') text[i++] = ' ';
      }
    }
    return text;
  }

  // "{" { "state" names | "controls" names | "position" a, b | "heading" a | NAME "'" "=" EXPR } "}"
  std::shared_ptr<const Model> ReadModelBody(std::size_t name_at,
                                             const std::vector<std::pair<std::string, double>>& params,
                                             const std::vector<SourceLocation>& param_where) {
    const std::size_t open = SkippedPos();
    Expect('{', "after the model header");
    ModelDeclaration d;
    d.name = model_name_;
    d.where = At(name_at);
    d.parameters = params;
    d.parameter_where = param_where;
    std::optional<std::size_t> state_at, controls_at, position_at, heading_at;
    struct Flow {
      std::string text;
      SourceLocation where;
      std::size_t name_pos;
    };
    std::map<std::string, Flow> flows;
    auto names = [&](std::vector<std::string>* out, std::vector<SourceLocation>* where,
                     const std::string& what) {
      for (;;) {
        const std::size_t p = SkippedPos();
        out->push_back(ReadName(what));
        if (where) where->push_back(At(p));
        if (!Accept(',')) break;
      }
    };
    for (;;) {
      const std::size_t at = SkippedPos();
      if (AtEnd()) Fail(open, "unclosed '{' of model " + model_name_);
      if (Accept('}')) break;
      if (!IsNameStart(text_[pos_]))
        Fail(at, "expected state, controls, position, heading or a flow NAME' = EXPR" + Found());
      const std::string word = ReadWord();
      auto once = [&](std::optional<std::size_t>* seen) {
        if (*seen) Fail(at, "'" + word + "' given twice in model " + model_name_ + " (first at " + Where(**seen) + ")");
        *seen = at;
      };
      if (Peek() == '\'') {
        ++pos_;
        if (!AcceptEquals()) Fail(pos_, "expected '=' after " + word + "'" + Found());
        const auto [b, e] = ScanExpression();
        if (b == e) Fail(b, "expected the right-hand side of " + word + "'" + Found());
        if (flows.count(word)) Fail(at, "the flow of '" + word + "' given twice (first at " + Where(flows[word].name_pos) + ")");
        flows[word] = Flow{SpanText(b, e), At(b), at};
      } else if (word == "state" || word == "states") {
        once(&state_at);
        d.states_where = At(at);
        names(&d.states, &d.state_where, "a state name");
      } else if (word == "controls" || word == "control") {
        once(&controls_at);
        d.controls_where = At(at);
        names(&d.controls, &d.control_where, "a control name");
      } else if (word == "position") {
        once(&position_at);
        d.position_where = At(at);
        names(&d.position, nullptr, "a state name");
      } else if (word == "heading") {
        once(&heading_at);
        d.heading_where = At(at);
        d.heading = ReadName("a state name");
      } else if (word == "atom" || word == "behaviour" || word == "behavior" || word == "plan" ||
                 word == "start" || word == "lambda" || word == "u_max" || word == "uncertainty") {
        Fail(at, "expected '}' closing model " + model_name_ + " (opened at " + Where(open) + ") before '" +
                     word + "'");
      } else {
        Fail(at, "unknown model statement '" + word +
                     "' (expected state, controls, position, heading or a flow " + word + "' = EXPR)");
      }
    }
    if (!state_at) Fail(open, "model " + model_name_ + " declares no state (e.g. 'state x, y, theta')");
    if (!controls_at) Fail(open, "model " + model_name_ + " declares no control (e.g. 'controls v, omega')");
    for (const auto& [name, f] : flows)
      if (std::find(d.states.begin(), d.states.end(), name) == d.states.end())
        Fail(f.name_pos, "'" + name + "' is not a state of model " + model_name_ + " (states: " +
                             Join(d.states) + ")");
    for (std::size_t i = 0; i < d.states.size(); ++i) {
      const auto it = flows.find(d.states[i]);
      if (it == flows.end())
        throw InputError(d.state_where[i], "state '" + d.states[i] + "' has no flow (write " +
                                                d.states[i] + "' = ...)");
      d.flow.push_back(it->second.text);
      d.flow_where.push_back(it->second.where);
    }
    return std::make_shared<DeclaredModel>(std::move(d));
  }

  // "{" { "initial_box" tuple | "disturbance" tuple | "sensor_error" const } "}",
  // each entry at most once.
  Uncertainty ParseUncertainty(const Model& model) {
    const std::size_t open = SkippedPos();
    Expect('{', "after 'uncertainty'");
    Uncertainty u;
    std::optional<std::size_t> box_at, disturbance_at, sensor_at;
    for (;;) {
      const std::size_t at = SkippedPos();
      if (AtEnd()) Fail(open, "unclosed '{'");
      if (Accept('}')) break;
      if (!IsNameStart(text_[pos_]))
        Fail(at, "expected initial_box, disturbance, sensor_error or '}'" + Found());
      const std::string word = ReadWord();
      auto once = [&](std::optional<std::size_t>* seen) {
        if (*seen) Fail(at, "'" + word + "' given twice (first at " + Where(**seen) + ")");
        *seen = at;
      };
      if (word == "initial_box") {
        once(&box_at);
        AcceptEquals();
        const auto bounds = ReadBounds(model.state_names(), "state", "initial_box");
        for (const auto& b : bounds) u.initial_box.push_back(b.value_or(0.0));
      } else if (word == "disturbance") {
        once(&disturbance_at);
        AcceptEquals();
        const auto& controls = model.control_names();
        const auto bounds = ReadBounds(controls, "control", "disturbance");
        for (std::size_t i = 0; i < controls.size(); ++i)
          if (bounds[i]) u.disturbance.emplace_back(controls[i], *bounds[i]);
      } else if (word == "sensor_error") {
        once(&sensor_at);
        AcceptEquals();
        const std::size_t vpos = SkippedPos();
        u.sensor_error = ReadConstant("sensor_error");
        if (!(*u.sensor_error >= 0)) Fail(vpos, "sensor_error must be >= 0");
      } else {
        Fail(at, "unknown entry '" + word +
                     "' in 'uncertainty' (expected initial_box, disturbance or sensor_error)");
      }
    }
    return u;
  }

  // "(" NAME "=" bound { "," NAME "=" bound } ")" naming some of `names`, or
  // one bound for each of them in order; every bound finite and >= 0.
  std::vector<std::optional<double>> ReadBounds(const std::vector<std::string>& names,
                                                const std::string& what, const std::string& owner) {
    const std::size_t open = SkippedPos();
    const auto entries = ReadTuple("after '" + owner + "'");
    std::vector<std::optional<double>> out(names.size());
    bool any_named = false;
    for (const auto& t : entries) any_named = any_named || !t.name.empty();
    if (!any_named && !entries.empty() && entries.size() != names.size())
      Fail(open, "the " + model_name_ + " has " + std::to_string(names.size()) + " " + what + "s (" +
                     Join(names) + "), " + owner + " has " + std::to_string(entries.size()) +
                     " (name them, e.g. " + names[0] + " = ..., to leave the others 0)");
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const TupleEntry& t = entries[k];
      std::size_t i = k;
      if (any_named) {
        if (t.name.empty()) Fail(t.pos, "name every " + what + " or none (e.g. " + names[0] + " = ...)");
        const auto it = std::find(names.begin(), names.end(), t.name);
        if (it == names.end())
          Fail(t.name_pos, "the " + model_name_ + " has no " + what + " '" + t.name +
                               "' (it has: " + Join(names) + ")");
        i = static_cast<std::size_t>(it - names.begin());
        if (out[i]) Fail(t.name_pos, what + " '" + t.name + "' given twice");
      }
      const double v = ConstantOf(t.begin, t.end, owner + " " + names[i]);
      if (!(v >= 0)) Fail(t.begin, owner + " " + names[i] + " must be >= 0");
      out[i] = v;
    }
    return out;
  }

  // { "until" expr | "for" const }, each at most once.
  void ParseModifiers(SynBlock* block, bool) {
    for (;;) {
      const std::size_t at = SkippedPos();
      if (PeekWord("until")) {
        if (block->interrupt) Fail(at, "'until' given twice");
        pos_ += 5;
        block->interrupt = ReadExpression();
      } else if (PeekWord("for")) {
        if (block->T) Fail(at, "'for' given twice");
        pos_ += 3;
        const std::size_t vpos = SkippedPos();
        const double T = ReadConstant("the timer");
        if (!(T > 0)) Fail(vpos, "the timer must be a positive number of seconds");
        block->T = T;
      } else {
        return;
      }
    }
  }

  void CheckNewName(const std::string& name, std::size_t at, const Program& p) {
    if (internal::IsReservedWord(name)) Fail(at, "'" + name + "' is a reserved word");
    if (p.alphabet.Find(name) >= 0) Fail(at, "'" + name + "' is already an atom");
    if (named_.count(name)) Fail(at, "'" + name + "' is already a behaviour");
  }

  void ParseAtom(Program* p) {
    const std::size_t name_at = SkippedPos();
    Atom atom;
    atom.name = ReadName("an atom name");
    CheckNewName(atom.name, name_at, *p);
    atom.where = At(name_at);
    if (PeekWord("u")) {
      pos_ += 1;
      if (!AcceptEquals()) Fail(pos_, "expected '=' after 'u'" + Found());
    }
    const std::size_t open = SkippedPos();
    const auto& controls = p->model->control_names();
    const auto entries = Arrange(ReadTuple("with the controls, e.g. u = (1, 0)"), controls, open,
                                 "control", "atom '" + atom.name + "'");
    for (const auto& t : entries) atom.u.push_back(ParseSpan(t.begin, t.end, slots_->table));
    SynBlock mods;
    ParseModifiers(&mods, true);
    if (!mods.T) Fail(name_at, "atom '" + atom.name + "' needs a timer: 'for SECONDS'");
    atom.interrupt = mods.interrupt;
    atom.T = *mods.T;
    p->alphabet.Add(std::move(atom));
  }

  void ParseNamedBehaviour(const Program& p) {
    const std::size_t name_at = SkippedPos();
    auto block = std::make_shared<SynBlock>();
    block->name = ReadName("a behaviour name");
    CheckNewName(block->name, name_at, p);
    block->pos = name_at;
    ParseModifiers(block.get(), false);
    ParseBlockBody(block.get(), 1);
    ParseModifiers(block.get(), false);
    NamedDef def;
    def.block = block;
    named_.emplace(block->name, std::move(def));
    named_order_.push_back(block->name);
  }

  // "{" { item } "}"
  void ParseBlockBody(SynBlock* block, int depth) {
    if (depth > kMaxNesting)
      Fail(SkippedPos(), "behaviours nested deeper than " + std::to_string(kMaxNesting));
    const std::size_t open = SkippedPos();
    Expect('{', "to open a behaviour");
    if (block->pos == 0 && block->name.empty()) block->pos = open;
    for (;;) {
      const std::size_t at = SkippedPos();
      if (AtEnd()) Fail(open, "unclosed '{'");
      const char c = text_[pos_];
      if (c == '}') {
        ++pos_;
        break;
      }
      SynItem item;
      item.pos = at;
      if (c == '{') {
        item.block = std::make_shared<SynBlock>();
        item.block->pos = at;
        ParseBlockBody(item.block.get(), depth + 1);
        ParseModifiers(item.block.get(), false);
      } else if (IsNameStart(c)) {
        item.name = ReadWord();
        if (internal::IsReservedWord(item.name))
          Fail(at, "'" + item.name + "' cannot appear here (expected an atom, a behaviour or '}')");
        if (Peek() == '(') ParseArguments(&item);
      } else {
        Fail(at, "expected an atom, a behaviour, '{' or '}'" + Found());
      }
      block->items.push_back(std::move(item));
    }
    if (block->items.empty()) Fail(open, depth == 0 ? "the plan is empty" : "empty behaviour");
  }

  // "(" [alpha] ["," beta] ")" or with names alpha = a, beta = b.
  void ParseArguments(SynItem* item) {
    item->has_args = true;
    const auto entries = ReadTuple("after '" + item->name + "'");
    bool have[2] = {false, false};
    bool named_seen = false;
    std::size_t positional = 0;
    for (const auto& t : entries) {
      int k;
      named_seen = named_seen || !t.name.empty();
      if (t.name.empty()) {
        if (named_seen) Fail(t.pos, "positional argument after a named one");
        k = static_cast<int>(positional++);
        if (k > 1) Fail(t.pos, "a scaled atom takes at most two arguments (alpha, beta)");
      } else if (t.name == "alpha") {
        k = 0;
      } else if (t.name == "beta") {
        k = 1;
      } else {
        Fail(t.name_pos, "unknown argument '" + t.name + "' (a scaled atom takes alpha and beta)");
      }
      if (have[k]) Fail(t.name.empty() ? t.pos : t.name_pos, std::string(k == 0 ? "alpha" : "beta") + " given twice");
      have[k] = true;
      const double v = ConstantOf(t.begin, t.end, k == 0 ? "alpha" : "beta");
      if (k == 0) {
        item->alpha = v;
      } else {
        if (!(v > 0)) Fail(t.begin, "beta must be positive");
        item->beta = v;
      }
    }
  }

  // --- resolution ------------------------------------------------------------
  void Resolve(const std::shared_ptr<SynBlock>& plan, Program* p) {
    alphabet_ = &p->alphabet;
    p->plan.interrupt = plan->interrupt;
    p->plan.T = plan->T;
    std::int64_t total = 0;
    for (const SynItem& entry : plan->items) {
      Behaviour b;
      std::int64_t atoms = 0;
      if (entry.block) {
        int height = 0;
        b = Build(*entry.block, 1, &height, &atoms);
      } else if (const int a = alphabet_->Find(entry.name); a >= 0) {
        b.where = At(entry.pos);
        BehaviourItem item;
        item.atom = ScaledFor(entry, a);
        b.items.push_back(item);
        atoms = 1;
      } else {
        NamedDef& def = Named(entry);
        b = *UseNamed(def, entry, 1, &atoms);
      }
      total = std::min<std::int64_t>(total + atoms, kMaxAtoms + 1);
      if (total > kMaxAtoms)
        Fail(entry.pos, "more than " + std::to_string(kMaxAtoms) + " atoms in the plan");
      p->plan.behaviours.push_back(std::move(b));
    }
    for (const auto& name : named_order_) {
      const NamedDef& def = named_.at(name);
      if (!def.used)
        Fail(def.block->pos, "behaviour '" + name + "' is defined but not used (use it or remove it)");
    }
  }

  ScaledAtom ScaledFor(const SynItem& item, int atom) const {
    ScaledAtom s;
    s.atom = atom;
    s.alpha = item.alpha;
    s.beta = item.beta;
    s.where = At(item.pos);
    return s;
  }

  NamedDef& Named(const SynItem& ref) {
    auto it = named_.find(ref.name);
    if (it == named_.end()) {
      std::string known;
      for (const auto& a : alphabet_->atoms()) known += (known.empty() ? "" : ", ") + a.name;
      for (const auto& n : named_order_) known += (known.empty() ? "" : ", ") + n;
      if (known.size() > 300) known = known.substr(0, 300) + ", ...";
      Fail(ref.pos, "unknown atom or behaviour '" + ref.name + "'" +
                        (known.empty() ? "" : " (known: " + known + ")"));
    }
    if (ref.has_args)
      Fail(ref.pos, "behaviour '" + ref.name + "' takes no arguments (only atoms are scaled)");
    return it->second;
  }

  std::shared_ptr<Behaviour> UseNamed(NamedDef& def, const SynItem& ref, int depth,
                                      std::int64_t* atoms) {
    def.used = true;
    if (def.state == 1) Fail(ref.pos, "behaviour '" + ref.name + "' contains itself");
    if (def.state == 0) {
      def.state = 1;
      if (depth > kMaxNesting)
        Fail(ref.pos, "behaviours nested deeper than " + std::to_string(kMaxNesting));
      def.built = std::make_shared<Behaviour>(Build(*def.block, depth, &def.height, &def.atoms));
      def.state = 2;
    }
    if (depth + def.height - 1 > kMaxNesting)
      Fail(ref.pos, "behaviours nested deeper than " + std::to_string(kMaxNesting));
    *atoms = def.atoms;
    return def.built;
  }

  Behaviour Build(const SynBlock& block, int depth, int* height, std::int64_t* atoms) {
    if (depth > kMaxNesting)
      Fail(block.pos, "behaviours nested deeper than " + std::to_string(kMaxNesting));
    Behaviour b;
    b.where = At(block.pos);
    b.name = block.name;
    b.interrupt = block.interrupt;
    b.T = block.T;
    *height = 1;
    *atoms = 0;
    for (const SynItem& s : block.items) {
      BehaviourItem item;
      std::int64_t n = 1;
      int h = 0;
      if (s.block) {
        item.behaviour = std::make_shared<Behaviour>(Build(*s.block, depth + 1, &h, &n));
      } else if (const int a = alphabet_->Find(s.name); a >= 0) {
        item.atom = ScaledFor(s, a);
      } else {
        NamedDef& def = Named(s);
        item.behaviour = UseNamed(def, s, depth + 1, &n);
        h = def.height;
      }
      *height = std::max(*height, h + 1);
      *atoms = std::min<std::int64_t>(*atoms + n, kMaxAtoms + 1);
      if (*atoms > kMaxAtoms)
        Fail(s.pos, "more than " + std::to_string(kMaxAtoms) + " atoms in the plan");
      b.items.push_back(std::move(item));
    }
    return b;
  }

  std::string_view text_;
  std::string file_;
  std::vector<std::size_t> line_starts_;
  std::size_t pos_ = 0;
  std::string model_name_;
  std::optional<PlanSlots> slots_;
  std::vector<std::string> loading_;  // model files being read, outermost first
  std::map<std::string, NamedDef> named_;
  std::vector<std::string> named_order_;
  const Alphabet* alphabet_ = nullptr;
};

// ---------------------------------------------------------------------------
// The canonical printer.

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& s : names) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

std::string FormatModel(const Model& model) {
  std::string out = "model " + model.name();
  const auto params = model.parameters();
  if (!params.empty()) {
    out += '(';
    for (std::size_t i = 0; i < params.size(); ++i)
      out += (i ? ", " : "") + params[i].first + " = " + FormatNumber(params[i].second);
    out += ')';
  }
  if (const auto* d = dynamic_cast<const DeclaredModel*>(&model)) {
    const ModelDeclaration& decl = d->declaration();
    out += " {\n  state " + JoinNames(decl.states) + "\n  controls " + JoinNames(decl.controls) + '\n';
    if (!decl.position.empty()) out += "  position " + JoinNames(decl.position) + '\n';
    if (!decl.heading.empty()) out += "  heading " + decl.heading + '\n';
    for (std::size_t i = 0; i < decl.states.size(); ++i)
      out += "  " + decl.states[i] + "' = " + d->written_flow()[i].ToString() + '\n';
    out += "}";
  }
  out += '\n';
  return out;
}

namespace {

class Printer {
 public:
  explicit Printer(const Program& p) : p_(p) {}

  std::string Print() {
    const Model& model = *p_.model;
    out_ += FormatModel(model);
    out_ += "start " + Tuple(model.state_names(), p_.start) + '\n';
    out_ += "lambda " + FormatNumber(p_.lambda) + '\n';
    if (!p_.u_max.empty()) out_ += "u_max " + Tuple(model.control_names(), p_.u_max) + '\n';
    if (p_.uncertainty) Uncertain(*p_.uncertainty, model);
    out_ += '\n';

    std::size_t width = 0;
    for (const Atom& a : p_.alphabet.atoms()) width = std::max(width, a.name.size());
    for (const Atom& a : p_.alphabet.atoms()) {
      std::vector<std::string> u;
      for (const auto& e : a.u) u.push_back(e.ToString());
      out_ += "atom " + a.name + std::string(width - a.name.size(), ' ') + " u = (";
      for (std::size_t i = 0; i < u.size(); ++i)
        out_ += (i ? ", " : "") + model.control_names()[i] + " = " + u[i];
      out_ += ')' + Modifiers(a.interrupt, a.T) + '\n';
    }

    // Named behaviours, each defined once, the ones it uses first.
    for (const auto& b : p_.plan.behaviours) CollectNamed(b);
    for (const Behaviour* b : named_) {
      out_ += "\nbehaviour " + b->name + Modifiers(b->interrupt, b->T) + " {\n";
      Items(*b, 2);
      out_ += "}\n";
    }

    out_ += "\nplan" + Modifiers(p_.plan.interrupt, p_.plan.T) + " {\n";
    for (const auto& b : p_.plan.behaviours) {
      if (b.name.empty() && !b.interrupt && !b.T && b.items.size() == 1 && b.items[0].is_atom()) {
        out_ += "  " + Scaled(b.items[0].atom) + '\n';  // one atom: a behaviour of its own
      } else {
        Entry(b, 2);
      }
    }
    out_ += "}\n";
    return out_;
  }

 private:
  static std::string Tuple(const std::vector<std::string>& names, const std::vector<double>& v) {
    std::string s = "(";
    for (std::size_t i = 0; i < v.size(); ++i)
      s += (i ? ", " : "") + (i < names.size() ? names[i] + " = " : "") + FormatNumber(v[i]);
    return s + ")";
  }

  void Uncertain(const Uncertainty& u, const Model& model) {
    if (u.initial_box.empty() && u.disturbance.empty() && !u.sensor_error) {
      out_ += "uncertainty {}\n";
      return;
    }
    out_ += "uncertainty {\n";
    if (!u.initial_box.empty())
      out_ += "  initial_box " + Tuple(model.state_names(), u.initial_box) + '\n';
    if (!u.disturbance.empty()) {
      out_ += "  disturbance (";
      for (std::size_t i = 0; i < u.disturbance.size(); ++i)
        out_ += (i ? ", " : "") + u.disturbance[i].first + " = " + FormatNumber(u.disturbance[i].second);
      out_ += ")\n";
    }
    if (u.sensor_error) out_ += "  sensor_error " + FormatNumber(*u.sensor_error) + '\n';
    out_ += "}\n";
  }

  static std::string Modifiers(const std::optional<Expression>& interrupt,
                               const std::optional<double>& T) {
    std::string s;
    if (interrupt) s += " until " + interrupt->ToString();
    if (T) s += " for " + FormatNumber(*T);
    return s;
  }

  std::string Scaled(const ScaledAtom& s) const {
    std::string out = p_.alphabet[s.atom].name;
    const bool a = s.alpha != 1.0 || std::signbit(s.alpha), b = s.beta != 1.0;
    if (a && b) return out + "(alpha = " + FormatNumber(s.alpha) + ", beta = " + FormatNumber(s.beta) + ")";
    if (a) return out + "(alpha = " + FormatNumber(s.alpha) + ")";
    if (b) return out + "(beta = " + FormatNumber(s.beta) + ")";
    return out;
  }

  void CollectNamed(const Behaviour& b) {
    for (const auto& item : b.items)
      if (!item.is_atom()) CollectNamed(*item.behaviour);
    if (!b.name.empty() && seen_.insert(b.name).second) named_.push_back(&b);
  }

  // One line "{ a b } until ... for ..." when every item is simple and it fits.
  std::string Inline(const Behaviour& b, int indent) const {
    std::string s = "{";
    for (const auto& item : b.items) {
      if (item.is_atom()) {
        s += " " + Scaled(item.atom);
      } else if (!item.behaviour->name.empty()) {
        s += " " + item.behaviour->name;
      } else {
        return "";
      }
    }
    s += " }" + Modifiers(b.interrupt, b.T);
    return indent + s.size() <= 96 ? s : "";
  }

  void Items(const Behaviour& b, int indent) {
    for (const auto& item : b.items) {
      if (item.is_atom()) {
        out_ += std::string(indent, ' ') + Scaled(item.atom) + '\n';
      } else {
        Entry(*item.behaviour, indent);
      }
    }
  }

  // A behaviour as an item: its name, or an inline block.
  void Entry(const Behaviour& b, int indent) {
    const std::string pad(indent, ' ');
    if (!b.name.empty()) {
      out_ += pad + b.name + '\n';
      return;
    }
    if (const std::string line = Inline(b, indent); !line.empty()) {
      out_ += pad + line + '\n';
      return;
    }
    out_ += pad + "{\n";
    Items(b, indent + 2);
    out_ += pad + "}" + Modifiers(b.interrupt, b.T) + '\n';
  }

  const Program& p_;
  std::string out_;
  std::set<std::string> seen_;
  std::vector<const Behaviour*> named_;
};

}  // namespace

Program ParseProgramText(std::string_view text, const std::string& file) {
  return TextParser(text, file).Parse();
}

std::shared_ptr<const Model> ParseModelText(std::string_view text, const std::string& file) {
  TextParser parser(text, file);
  return parser.ParseModelFile();
}

bool IsModelText(std::string_view text, const std::string& file) {
  if (LooksLikeJson(text)) return false;
  TextParser parser(text, file);
  return parser.IsModelAlone();
}

std::string FormatProgram(const Program& program) {
  MDLE_DEMAND(program.model != nullptr);
  return Printer(program).Print();
}

}  // namespace mdle::automata
