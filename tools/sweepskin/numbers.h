// Numbers in and out of the commands: every number an option takes is finite and within the
// range the option allows, and no output carries a non-finite one. NaN fails every comparison, so
// a check written as `x < min || x > max` (CLI::Range's included) lets it through; these check
// that a number lies inside its range instead.
#pragma once

#include <CLI/CLI.hpp>

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sweepskin::cli {

// Ranges the commands share: angles of a turn either way, and numbers with no range of their own
// (times, which clips clamp to their keys; axes) that stay finite as floats.
constexpr double kMaxDegrees = 360.0;
constexpr double kMaxFloat = std::numeric_limits<float>::max();

// Whether `text` is one number, without blanks or anything after it, from `min` to `max` (not
// NaN, not infinite); if so it goes to `value`.
bool parse_number(const std::string& text, double min, double max, double* value);

// The items of `text` between `separator`s (an empty text is one empty item).
std::vector<std::string> split(const std::string& text, char separator);

// CLI11's check of an option that takes one number from `min` to `max`.
CLI::Validator number_from(double min, double max);

// "from MIN to MAX", the range as the checks' sentences give it.
std::string range_text(double min, double max);

// Throws CommandError naming `output` and the field unless every number in `json` is finite.
void require_finite(const nlohmann::ordered_json& json, const std::string& output);
// The same for `text`, a JSON document dumped elsewhere by nlohmann, which writes NaN and
// infinities as null: there a null counts as such a number, except as the value of a key named
// `nullable` (empty: none may be null).
void require_finite_text(const std::string& text, const std::string& output,
                         const std::string& nullable = "");

}  // namespace sweepskin::cli
