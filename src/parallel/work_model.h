// The work model's coefficients (paper Eq. 1: WL = a NT + b NS + c NP), in seconds of thread CPU time
// per triangle, per span and per pixel of the bounding-box estimate, so that an estimated work is an
// estimated render time. tools/calibrate_work_model fits them by least squares from measured per-rank
// render times and writes data/work-model.json; the renderer reads that file.
#pragma once

#include "parallel/workload.h"

#include <string>

namespace tetscan {

// Defaults measured on the development machine (the values shipped in data/work-model.json), used when
// no file is found. Only their ratios matter to the partition.
constexpr WorkCoefficients kDefaultWorkCoefficients{0.0, 5.23670404311634e-07, 6.570183855567958e-09};

// Reads {"a":.., "b":.., "c":..} (other keys, such as the fit report, are ignored). Throws InputError
// naming the file if it is not JSON, a coefficient is missing, not a finite number or negative, or all are 0.
WorkCoefficients readWorkModel(const std::string &path);

// The work model file the renderer uses: $TETSCAN_WORK_MODEL if set, else data/work-model.json of the
// source tree if it exists, else empty (use kDefaultWorkCoefficients).
std::string defaultWorkModelPath();

} // namespace tetscan
