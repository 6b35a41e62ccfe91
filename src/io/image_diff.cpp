// Image comparison statistics and heat map (pure functions: no file access here).
#include "io/image_diff.h"

#include "core/check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tetscan {

namespace {

// A 3x5 bitmap font for the legend's numbers, one row per byte (bit 2 is the left column), so the
// heat map needs no font library.
struct Glyph {
    char c;
    unsigned char rows[5];
};
constexpr Glyph kGlyphs[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'.', {0, 0, 0, 0, 2}}, {'e', {7, 4, 6, 4, 7}},
    {'-', {0, 0, 7, 0, 0}}, {'+', {0, 2, 7, 2, 0}},
};
constexpr int kFontScale = 2;                        // each font dot is 2x2 pixels
constexpr int kGlyphAdvance = (3 + 1) * kFontScale;  // glyph width plus one dot of spacing
constexpr int kLegendHeight = 34;                    // bar (10) + gaps + text (10)
constexpr int kMinHeatMapWidth = 200;                // room for three labels like "1.2e-05"

const Glyph *glyphFor(char c) {
    for (const Glyph &g : kGlyphs)
        if (g.c == c) return &g;
    return nullptr;
}

void setPixel(Image &img, int x, int y, const float rgb[3]) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    float *p = img.pixel(x, y);
    p[0] = rgb[0], p[1] = rgb[1], p[2] = rgb[2], p[3] = 1;
}

int textWidth(const std::string &text) { return int(text.size()) * kGlyphAdvance - kFontScale; }

void drawText(Image &img, int x0, int y0, const std::string &text) {
    const float white[3] = {1, 1, 1};
    for (size_t i = 0; i < text.size(); ++i) {
        const Glyph *g = glyphFor(text[i]);
        if (!g) continue;
        for (int row = 0; row < 5; ++row)
            for (int col = 0; col < 3; ++col)
                if (g->rows[row] & (4 >> col))
                    for (int dy = 0; dy < kFontScale; ++dy)
                        for (int dx = 0; dx < kFontScale; ++dx)
                            setPixel(img, x0 + int(i) * kGlyphAdvance + col * kFontScale + dx,
                                     y0 + row * kFontScale + dy, white);
    }
}

std::string label(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2g", v);
    return buf;
}

// |a - b| with NaN (in either) as +inf, so that it fails every threshold.
inline double valueError(float a, float b) {
    const double e = std::fabs(double(a) - double(b));
    return std::isnan(e) ? HUGE_VAL : e;
}

} // namespace

const char *channelName(int channel) {
    static const char *names[] = {"R", "G", "B", "A"};
    return (channel >= 0 && channel < 4) ? names[channel] : "?";
}

void heatColor(double t, float rgb[3]) {
    // Black -> blue -> red -> yellow -> white, in four equal steps.
    static const float stops[5][3] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}};
    t = std::isnan(t) ? 1.0 : std::clamp(t, 0.0, 1.0);
    const double x = t * 4;
    const int k = std::min(3, int(x));
    const double w = x - k;
    for (int c = 0; c < 3; ++c) rgb[c] = float(stops[k][c] + w * (stops[k + 1][c] - stops[k][c]));
}

DiffStats diffImages(const Image &a, const Image &b, int channels, const DiffThresholds &thresholds) {
    TETSCAN_CHECK(a.width == b.width && a.height == b.height && channels >= 1 && channels <= 4);
    DiffStats st;
    st.width = a.width, st.height = a.height, st.channels = channels;
    st.values = (long long)a.width * a.height * channels;
    double sum = 0, sumSq = 0;
    st.maxError = -1;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const float *pa = a.pixel(x, y), *pb = b.pixel(x, y);
            for (int c = 0; c < channels; ++c) {
                const double e = valueError(pa[c], pb[c]);
                sum += e;
                sumSq += e * e;
                if (e > st.maxError) st.maxError = e, st.maxX = x, st.maxY = y, st.maxChannel = c;
                if (e > thresholds.fail) ++st.overThreshold;
            }
        }
    if (st.values == 0) st.maxError = 0;
    const double n = double(std::max<long long>(st.values, 1));
    st.meanError = sum / n;
    st.rmsError = std::sqrt(sumSq / n);
    st.psnr = st.rmsError > 0 ? 20 * std::log10(1 / st.rmsError) : HUGE_VAL;
    st.overThresholdPercent = 100.0 * double(st.overThreshold) / n;
    st.failedPercent = st.overThresholdPercent > thresholds.failPercent;
    st.failedHard = st.maxError > thresholds.hardFail;
    return st;
}

Image diffHeatMap(const Image &a, const Image &b, int channels, double scaleMax) {
    TETSCAN_CHECK(a.width == b.width && a.height == b.height && channels >= 1 && channels <= 4);
    if (!(scaleMax > 0) || !std::isfinite(scaleMax)) scaleMax = 1;
    const int width = std::max(a.width, kMinHeatMapWidth);
    Image out(width, a.height + kLegendHeight);
    const float background[3] = {0.15f, 0.15f, 0.15f};
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) setPixel(out, x, y, background);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const float *pa = a.pixel(x, y), *pb = b.pixel(x, y);
            double e = 0;
            for (int c = 0; c < channels; ++c) e = std::max(e, valueError(pa[c], pb[c]));
            float rgb[3];
            heatColor(e / scaleMax, rgb);
            setPixel(out, x, y, rgb);
        }
    // Legend: the colour bar from 0 to scaleMax, its two ends and middle labelled.
    const int barLeft = 6, barRight = width - 6, barTop = a.height + 4, barBottom = barTop + 10;
    for (int x = barLeft; x < barRight; ++x) {
        float rgb[3];
        heatColor(double(x - barLeft) / double(barRight - 1 - barLeft), rgb);
        for (int y = barTop; y < barBottom; ++y) setPixel(out, x, y, rgb);
    }
    const int textTop = barBottom + 4;
    const std::string lo = "0", mid = label(0.5 * scaleMax), hi = label(scaleMax);
    drawText(out, barLeft, textTop, lo);
    drawText(out, (barLeft + barRight - textWidth(mid)) / 2, textTop, mid);
    drawText(out, barRight - textWidth(hi), textTop, hi);
    return out;
}

} // namespace tetscan
