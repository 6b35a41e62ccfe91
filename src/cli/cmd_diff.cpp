// `tetscan diff A B`: compares two images for CI (SPEC section 2) with idiff's rule. Exit codes of its
// own: 0 pass, 1 fail, 2 unusable input (unreadable file, size or channel mismatch, bad thresholds).
#include "cli/commands.h"
#include "core/error.h"
#include "io/image_diff.h"
#include "io/image_io.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace tetscan {

namespace {

constexpr int kDiffPass = 0, kDiffFail = 1, kDiffUnusable = 2;

struct DiffOptions {
    std::string a, b, heatmap;
    DiffThresholds thresholds;
    bool json = false;
};

std::string number(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

int unusable(const std::string &message) {
    std::fprintf(stderr, "tetscan diff: %s\n", message.c_str());
    return kDiffUnusable;
}

int runDiff(const DiffOptions &o) {
    const DiffThresholds &t = o.thresholds;
    if (!(t.fail >= 0) || !(t.failPercent >= 0 && t.failPercent <= 100) || !(t.hardFail >= 0))
        return unusable("thresholds must be --fail >= 0, 0 <= --failpercent <= 100, --hardfail >= 0");
    if (!o.heatmap.empty()) {
        try {
            if (imageFormatFromPath(o.heatmap) != ImageFormat::Png) return unusable(o.heatmap + ": the heat map is a .png");
        } catch (const UsageError &e) {
            return unusable(e.what());
        }
    }
    Image a, b;
    int channelsA = 0, channelsB = 0;
    try {
        a = readImage(o.a, &channelsA);
        b = readImage(o.b, &channelsB);
    } catch (const Error &e) {
        return unusable(e.what());
    }
    if (a.width != b.width || a.height != b.height)
        return unusable("size mismatch: " + o.a + " is " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                        ", " + o.b + " is " + std::to_string(b.width) + "x" + std::to_string(b.height));
    const int channels = std::min(channelsA, 4);
    if (std::min(channelsA, 4) != std::min(channelsB, 4))
        return unusable("channel mismatch: " + o.a + " has " + std::to_string(channelsA) + " channels, " + o.b +
                        " has " + std::to_string(channelsB) + " (compare an EXR with an EXR, a PNG with a PNG)");

    const DiffStats st = diffImages(a, b, channels, t);
    if (!o.heatmap.empty()) {
        try {
            writeImage(diffHeatMap(a, b, channels, std::max(st.maxError, t.fail)), o.heatmap);
        } catch (const Error &e) {
            return unusable(e.what());
        }
    }
    const char *verdict = st.pass() ? "PASS" : "FAIL";
    if (o.json) {
        nlohmann::json j = {{"a", o.a},
                            {"b", o.b},
                            {"width", st.width},
                            {"height", st.height},
                            {"channels", st.channels},
                            {"values", st.values},
                            {"mean_error", st.meanError},
                            {"rms_error", st.rmsError},
                            {"psnr_db", finiteOrNull(st.psnr)},
                            {"max_error", finiteOrNull(st.maxError)},
                            {"max_pixel", {st.maxX, st.maxY}},
                            {"max_channel", channelName(st.maxChannel)},
                            {"over_threshold", st.overThreshold},
                            {"over_threshold_percent", st.overThresholdPercent},
                            {"thresholds", {{"fail", t.fail}, {"failpercent", t.failPercent},
                                            {"hardfail", finiteOrNull(t.hardFail)}}},
                            {"pass", st.pass()}};
        if (!o.heatmap.empty()) j["heatmap"] = o.heatmap;
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("%s vs %s: %dx%d, %d channels\n", o.a.c_str(), o.b.c_str(), st.width, st.height, st.channels);
        std::printf("  mean error %s, RMS %s, PSNR %s dB\n", number(st.meanError).c_str(), number(st.rmsError).c_str(),
                    number(st.psnr).c_str());
        std::printf("  max error %s at pixel (%d, %d) channel %s\n", number(st.maxError).c_str(), st.maxX, st.maxY,
                    channelName(st.maxChannel));
        std::printf("  %lld of %lld values (%s%%) over %s\n", st.overThreshold, st.values,
                    number(st.overThresholdPercent).c_str(), number(t.fail).c_str());
        std::string why;
        if (st.failedPercent)
            why += " (more than " + number(t.failPercent) + "% of values over " + number(t.fail) + ")";
        if (st.failedHard) why += " (max error over the hard limit " + number(t.hardFail) + ")";
        std::printf("%s%s\n", verdict, why.c_str());
        if (!o.heatmap.empty()) std::printf("heat map: %s\n", o.heatmap.c_str());
    }
    return st.pass() ? kDiffPass : kDiffFail;
}

} // namespace

void addDiffCommand(CLI::App &app, CommandAction &run) {
    auto options = std::make_shared<DiffOptions>();
    CLI::App *cmd = app.add_subcommand("diff", "Compare two images (EXR or PNG): exit 0 pass, 1 fail, 2 unusable input");
    cmd->add_option("A", options->a, "First image")->required();
    cmd->add_option("B", options->b, "Second image")->required();
    cmd->add_option("--fail", options->thresholds.fail, "A value fails if its error exceeds this (default 1e-6)");
    cmd->add_option("--failpercent", options->thresholds.failPercent,
                    "Fail if more than this percentage of values fail (default 0)");
    cmd->add_option("--hardfail", options->thresholds.hardFail, "Fail if any error exceeds this (default: none)");
    cmd->add_option("--heatmap", options->heatmap, "Write a colour-coded error image with a legend (.png)");
    cmd->add_flag("--json", options->json, "Print the figures as JSON");
    cmd->callback([options, &run] { run = [options] { return runDiff(*options); }; });
}

} // namespace tetscan
