// The rig file (baker/src/rig_file.cpp): every input parses or gets one sentence naming it, and a
// parsed rig written again (rig_json) parses to the same joints.
#include <string>

#include "fuzz_target.h"
#include "sweepskin/baker/scan.h"

using sweepskin::baker::Rig;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name = "fuzz.rig.json";
    Rig rig;
    std::string error;
    if (!sweepskin::baker::parse_rig(std::string(reinterpret_cast<const char*>(data), size), name,
                                     &rig, &error)) {
        SWEEPSKIN_FUZZ_CHECK(sweepskin::fuzz::one_sentence(error, name),
                             "the error names the file");
        return 0;
    }
    Rig again;
    SWEEPSKIN_FUZZ_CHECK(
        sweepskin::baker::parse_rig(sweepskin::baker::rig_json(rig), name, &again, &error),
        "a parsed rig written again parses");
    SWEEPSKIN_FUZZ_CHECK(again.joints.size() == rig.joints.size(), "and keeps its joints");
    return 0;
}
