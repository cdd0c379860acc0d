// The rig JSON of `sweepskin rig` (schema in the README): units, up, feature points, joints.
#include <cmath>

#include <nlohmann/json.hpp>

#include "sweepskin/baker/scan.h"

namespace sweepskin::baker {
namespace {

nlohmann::ordered_json vec_json(const glm::vec3& v) {
    return {v.x, v.y, v.z};
}

struct BadRig {
    std::string what;
};

glm::vec3 vec_of(const nlohmann::json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3) throw BadRig{where + " is not an array of three numbers"};
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) {
        if (!j[i].is_number()) throw BadRig{where + " is not an array of three numbers"};
        v[i] = j[i].get<float>();
        if (!std::isfinite(v[i])) throw BadRig{where + " has a non-finite coordinate"};
    }
    return v;
}

}  // namespace

const glm::vec3* Rig::feature(const std::string& name) const {
    for (const auto& [n, p] : feature_points)
        if (n == name) return &p;
    return nullptr;
}

const RigJoint* Rig::joint(const std::string& name) const {
    for (const RigJoint& j : joints)
        if (j.name == name) return &j;
    return nullptr;
}

std::string rig_json(const Rig& rig) {
    nlohmann::ordered_json j;
    j["units"] = rig.units;
    if (rig.up) j["up"] = vec_json(*rig.up);
    nlohmann::ordered_json points = nlohmann::ordered_json::object();
    for (const auto& [name, p] : rig.feature_points) points[name] = vec_json(p);
    j["feature_points"] = points;
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (const RigJoint& joint : rig.joints) {
        nlohmann::ordered_json o = {
            {"name", joint.name},
            {"parent", joint.parent.empty() ? nlohmann::ordered_json()
                                            : nlohmann::ordered_json(joint.parent)},
            {"position", vec_json(joint.position)}};
        if (!joint.rule.empty()) o["rule"] = joint.rule;
        joints.push_back(o);
    }
    j["joints"] = joints;
    // What detection wrote: how it placed each point, where its rules disagree.
    if (!rig.feature_rules.empty()) {
        nlohmann::ordered_json rules = nlohmann::ordered_json::object();
        for (const auto& [name, rule] : rig.feature_rules) rules[name] = rule;
        j["feature_point_rules"] = rules;
        nlohmann::ordered_json disagreements = nlohmann::ordered_json::array();
        for (const RigDisagreement& d : rig.disagreements)
            disagreements.push_back({{"name", d.name},
                                     {"kept", d.kept},
                                     {"other", d.other},
                                     {"other_position", vec_json(d.other_position)},
                                     {"apart", d.apart},
                                     {"why", d.why}});
        j["disagreements"] = disagreements;
    }
    return j.dump(2) + "\n";
}

bool parse_rig(const std::string& text, const std::string& name, Rig* rig, std::string* error) {
    *rig = Rig();
    try {
        const nlohmann::json j = nlohmann::json::parse(text);
        if (!j.is_object()) throw BadRig{"is not a JSON object"};
        if (j.contains("units")) {
            if (!j["units"].is_string()) throw BadRig{"\"units\" is not a string"};
            rig->units = j["units"].get<std::string>();
        }
        if (j.contains("up")) {
            const glm::vec3 up = vec_of(j["up"], "\"up\"");
            const float len = std::sqrt(up.x * up.x + up.y * up.y + up.z * up.z);
            if (!(len > 0)) throw BadRig{"\"up\" is the zero vector"};
            rig->up = up / len;
        }
        if (j.contains("feature_points")) {
            if (!j["feature_points"].is_object())
                throw BadRig{"\"feature_points\" is not an object"};
            for (const auto& [key, value] : j["feature_points"].items())
                rig->feature_points.push_back(
                    {key, vec_of(value, "feature point \"" + key + "\"")});
        }
        if (j.contains("joints")) {
            if (!j["joints"].is_array()) throw BadRig{"\"joints\" is not an array"};
            for (const nlohmann::json& joint : j["joints"]) {
                if (!joint.is_object() || !joint.contains("name") || !joint["name"].is_string())
                    throw BadRig{"a joint has no \"name\" string"};
                RigJoint r;
                r.name = joint["name"].get<std::string>();
                if (joint.contains("parent") && !joint["parent"].is_null()) {
                    if (!joint["parent"].is_string())
                        throw BadRig{"joint \"" + r.name + "\" has a parent that is not a string"};
                    r.parent = joint["parent"].get<std::string>();
                }
                if (!joint.contains("position"))
                    throw BadRig{"joint \"" + r.name + "\" has no \"position\""};
                r.position = vec_of(joint["position"], "the position of joint \"" + r.name + "\"");
                if (rig->joint(r.name)) throw BadRig{"joint \"" + r.name + "\" appears twice"};
                rig->joints.push_back(r);
            }
        }
    } catch (const nlohmann::json::exception& e) {
        *error = name + ": is not valid JSON (" + e.what() + ").";
        return false;
    } catch (const BadRig& e) {
        *error = name + ": " + e.what + ".";
        return false;
    }
    return true;
}

}  // namespace sweepskin::baker
