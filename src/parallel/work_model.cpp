#include "parallel/work_model.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace tetscan {

WorkCoefficients readWorkModel(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", "cannot open the work model file");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text.str());
    } catch (const nlohmann::json::parse_error &e) {
        throw InputError(path, byteWhere(e.byte), "not valid JSON");
    }
    if (!j.is_object()) throw InputError(path, "", "the work model must be a JSON object with keys a, b, c");
    WorkCoefficients k;
    for (auto [key, slot] : {std::pair<const char *, double *>{"a", &k.a}, {"b", &k.b}, {"c", &k.c}}) {
        if (!j.contains(key) || !j[key].is_number())
            throw InputError(path, "", std::string("coefficient \"") + key + "\" is missing or not a number");
        *slot = j[key].get<double>();
        if (!std::isfinite(*slot) || *slot < 0)
            throw InputError(path, "", std::string("coefficient \"") + key + "\" must be finite and >= 0");
    }
    if (k.a == 0 && k.b == 0 && k.c == 0) throw InputError(path, "", "coefficients a, b, c are all 0");
    return k;
}

std::string defaultWorkModelPath() {
    if (const char *env = std::getenv("TETSCAN_WORK_MODEL")) return env;
#ifdef TETSCAN_DATA_DIR
    const std::string shipped = std::string(TETSCAN_DATA_DIR) + "/work-model.json";
    std::error_code ec;
    if (std::filesystem::is_regular_file(shipped, ec)) return shipped;
#endif
    return {};
}

} // namespace tetscan
