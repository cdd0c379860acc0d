#include "numbers.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "commands.h"

namespace sweepskin::cli {

bool parse_number(const std::string& text, double min, double max, double* value) {
    // strtod would skip leading blanks; it reads "nan" and "inf", which the range refuses.
    if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !(v >= min && v <= max)) return false;
    *value = v;
    return true;
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> items;
    for (size_t at = 0;;) {
        const size_t next = text.find(separator, at);
        items.push_back(text.substr(at, next - at));
        if (next == std::string::npos) return items;
        at = next + 1;
    }
}

std::string range_text(double min, double max) {
    char text[64];
    std::snprintf(text, sizeof text, "from %g to %g", min, max);
    return text;
}

CLI::Validator number_from(double min, double max) {
    // Bounds that only keep a float finite are no range to speak of.
    const std::string what = min == -kMaxFloat && max == kMaxFloat
                                 ? "a finite number"
                                 : "a number " + range_text(min, max);
    return CLI::Validator(
        [min, max, what](std::string& input) {
            double value;
            return parse_number(input, min, max, &value) ? std::string()
                                                         : "'" + input + "' is not " + what + ".";
        },
        what);
}

namespace {

// `nullable` null: nulls are what the document means; else they are numbers lost, except under
// that key.
void require_finite(const nlohmann::ordered_json& json, const std::string& output,
                    const std::string* nullable, const std::string& field) {
    if (json.is_number_float() ? !std::isfinite(json.get<double>()) : json.is_null() && nullable)
        throw CommandError(output + ": " + (field.empty() ? "the value" : field) +
                           " is not a finite number, so nothing is written.");
    if (json.is_array())
        for (size_t i = 0; i < json.size(); ++i)
            require_finite(json[i], output, nullable, field + "[" + std::to_string(i) + "]");
    if (json.is_object())
        for (const auto& [key, value] : json.items())
            if (!(nullable && key == *nullable && value.is_null()))
                require_finite(value, output, nullable, field.empty() ? key : field + "." + key);
}

}  // namespace

void require_finite(const nlohmann::ordered_json& json, const std::string& output) {
    require_finite(json, output, nullptr, "");
}

void require_finite_text(const std::string& text, const std::string& output,
                         const std::string& nullable) {
    require_finite(nlohmann::ordered_json::parse(text), output, &nullable, "");
}

}  // namespace sweepskin::cli
