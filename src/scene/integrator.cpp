// The integrator factory: the names `--integrator` accepts (SPEC section 4).
#include "scene/integrator.h"

#include "core/error.h"
#include "scene/accurate_integrator.h"
#include "scene/midpoint_integrator.h"

namespace tetscan {

std::vector<std::string> integratorNames() { return {"accurate", "midpoint"}; }

std::unique_ptr<SegmentIntegrator> makeIntegrator(const std::string &name, const TransferFunction &tf) {
    if (name == "accurate") return std::make_unique<AccurateIntegrator>(tf);
    if (name == "midpoint") return std::make_unique<MidpointIntegrator>(tf);
    std::string known;
    for (const std::string &n : integratorNames()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown integrator \"" + name + "\" (known: " + known + ")");
}

} // namespace tetscan
