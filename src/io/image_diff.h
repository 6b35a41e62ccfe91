// Image comparison for CI (SPEC section 2, `tetscan diff`): pure statistics on two images of the same
// size, the pass/fail rule of OpenImageIO's idiff, and a heat map of the error with a legend.
#pragma once

#include "core/image.h"

#include <limits>
#include <string>

namespace tetscan {

// "Fail if more than failPercent % of the values exceed `fail`, or any exceeds `hardFail`." The
// defaults are idiff's (OpenImageIO): fail 1e-6, failpercent 0, hardfail infinity: any value off by
// more than a float rounding of a value near 1 fails, and no single outlier is tolerated.
struct DiffThresholds {
    double fail = 1e-6;
    double failPercent = 0;
    double hardFail = std::numeric_limits<double>::infinity();
};

struct DiffStats {
    int width = 0, height = 0, channels = 0;
    long long values = 0;          // width * height * channels
    double meanError = 0;          // mean |a - b| over all values
    double rmsError = 0;           // sqrt(mean (a - b)^2)
    double psnr = 0;               // 20 log10(1 / rms), peak value 1; +inf for identical images
    double maxError = 0;           // largest |a - b|
    int maxX = 0, maxY = 0;        // its pixel (column from the left, row from the top)
    int maxChannel = 0;            // its channel (0..3: R, G, B, A)
    long long overThreshold = 0;   // values with |a - b| > fail
    double overThresholdPercent = 0;
    bool failedPercent = false, failedHard = false;
    bool pass() const { return !failedPercent && !failedHard; }
};

// Compares the first `channels` (1..4) channels. Both images must have the same size (checked:
// the caller explains a mismatch to the user before calling). A NaN in either image counts as an
// infinite error: it exceeds every threshold.
DiffStats diffImages(const Image &a, const Image &b, int channels, const DiffThresholds &thresholds);

// Per pixel the largest channel error, coloured from black (0) through blue, red and yellow to white
// (at `scaleMax`), above a legend strip: the colour bar with its values at both ends and the middle.
// The result is opaque (alpha 1) and at least wide enough for the legend.
Image diffHeatMap(const Image &a, const Image &b, int channels, double scaleMax);

const char *channelName(int channel);
// The heat-map colour of t in [0, 1] (exposed for tests of the legend).
void heatColor(double t, float rgb[3]);

} // namespace tetscan
