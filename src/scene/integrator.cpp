// The integrator factory: the names `--integrator` accepts (SPEC section 4); the default block walk.
#include "scene/integrator.h"

#include "core/error.h"
#include "scene/accurate_integrator.h"
#include "scene/midpoint_integrator.h"
#include "scene/preintegrated_integrator.h"

#include <algorithm>
#include <cctype>

namespace tetscan {

size_t SegmentIntegrator::addSegments(const RaySegment *segments, size_t count, Rgba &acc,
                                      double terminateBelow) const {
    for (size_t i = 0; i < count; ++i) {
        if (1.0 - acc.a < terminateBelow) return i; // what is left can add at most 1 - A per channel
        addSegment(segments[i].sFront, segments[i].sBack, segments[i].length, acc);
    }
    return count;
}

std::vector<std::string> integratorNames() { return {"accurate", "midpoint", "preintegrated"}; }

std::unique_ptr<SegmentIntegrator> makeIntegrator(const std::string &name, const TransferFunction &tf) {
    if (name == "accurate") return std::make_unique<AccurateIntegrator>(tf);
    if (name == "midpoint") return std::make_unique<MidpointIntegrator>(tf);
    if (name == "preintegrated") return std::make_unique<PreintegratedIntegrator>(tf);
    const std::string prefix = "preintegrated:";
    if (name.compare(0, prefix.size(), prefix) == 0) {
        const std::string digits = name.substr(prefix.size());
        const bool number = !digits.empty() && digits.size() <= 6 &&
                            std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit((unsigned char)c); });
        if (!number) throw UsageError("integrator \"" + name + "\": the table size after \"preintegrated:\" must be a whole number");
        return std::make_unique<PreintegratedIntegrator>(tf, std::stoi(digits));
    }
    std::string known;
    for (const std::string &n : integratorNames()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown integrator \"" + name + "\" (known: " + known + "[:N])");
}

} // namespace tetscan
