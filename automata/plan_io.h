#pragma once
/// @file Reading and writing programs: `mdle-plan/1` JSON and the `.mdle` text
/// language (docs/LANGUAGE.md). The two convert both ways without loss.

#include <nlohmann/json.hpp>
#include <memory>
#include <string>
#include <string_view>

#include "automata/plan.h"

namespace mdle::automata {

/// Parses an `mdle-plan/1` document. `file` names it in errors, which carry
/// the JSON field path (e.g. `alphabet.turn.u[1]`).
/// @throws InputError on any bad field; the result passes Validate().
Program ProgramFromJson(const nlohmann::json& doc, const std::string& file);
/// The same from an ordered document: the alphabet keeps the file's order
/// (nlohmann::json sorts object keys).
Program ProgramFromJson(const nlohmann::ordered_json& doc, const std::string& file);

/// The `mdle-plan/1` document of a program (keys in a fixed order).
nlohmann::ordered_json ProgramToJson(const Program& program);

/// ProgramToJson pretty-printed: a value on one line when it fits in 96
/// columns, else one entry a line; ends with a newline. Deterministic.
std::string FormatProgramJson(const Program& program);

/// Parses the `.mdle` text language.
/// @throws InputError with file:line:column.
Program ParseProgramText(std::string_view text, const std::string& file);

/// Parses a model file: one `model NAME(...) { ... }` declaration (or
/// `model NAME(...) from "other.mdle"`) and nothing else.
/// @throws InputError with file:line:column.
std::shared_ptr<const Model> ParseModelText(std::string_view text, const std::string& file);

/// Whether the text is a model declaration alone (a model file, which `mdle
/// check` checks on its own). @throws InputError when the model statement is bad.
bool IsModelText(std::string_view text, const std::string& file);

/// The model statement of the text language: `model unicycle`, `model
/// car(wheelbase = 0.5)`, or a declared model's whole block; ends with a newline.
std::string FormatModel(const Model& model);

/// The canonical `.mdle` text of a program: FormatProgram(Parse(FormatProgram(p)))
/// == FormatProgram(p) (so `mdle fmt` is idempotent).
std::string FormatProgram(const Program& program);

/// Parses JSON text into a program, turning a syntax error into an
/// InputError with file:line:column.
Program ParseProgramJson(std::string_view text, const std::string& file);

/// Reads a program from a file: JSON if its first non-blank character is
/// '{', the text language otherwise.
/// @throws InputError naming the file (unreadable, too large, malformed).
Program LoadProgram(const std::string& path);

/// Whether a file holds JSON (first non-blank character '{').
bool LooksLikeJson(std::string_view text);

/// Parses JSON text with nlohmann, turning a syntax error into an InputError
/// with file:line:column (shared by every loader of mdle's JSON formats).
/// A key appearing twice in one object is an error too.
nlohmann::json ParseJsonText(std::string_view text, const std::string& file);
/// The same keeping object keys in file order; also rejects duplicate keys.
nlohmann::ordered_json ParseOrderedJsonText(std::string_view text, const std::string& file);

}  // namespace mdle::automata
