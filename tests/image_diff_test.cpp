// Image statistics, idiff's verdict rule and the heat map.
#include "io/image_diff.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tetscan {
namespace {

Image constant(int w, int h, float v) {
    Image img(w, h);
    for (float &x : img.rgba) x = v;
    return img;
}

TEST(ImageDiff, IdenticalImagesPassWithInfinitePsnr) {
    const Image a = constant(8, 4, 0.3f);
    const DiffStats st = diffImages(a, a, 4, {});
    EXPECT_TRUE(st.pass());
    EXPECT_EQ(st.values, 8 * 4 * 4);
    EXPECT_EQ(st.maxError, 0);
    EXPECT_EQ(st.meanError, 0);
    EXPECT_TRUE(std::isinf(st.psnr));
}

TEST(ImageDiff, StatisticsOfAKnownDifference) {
    Image a = constant(10, 10, 0.5f), b = a;
    b.pixel(3, 7)[1] += 0.25f;             // one value off by 0.25 in G
    for (int x = 0; x < 10; ++x) b.pixel(x, 0)[0] += 1.0f / 1024; // ten values off by 2^-10 in R
    const DiffStats st = diffImages(a, b, 4, {});
    EXPECT_DOUBLE_EQ(st.maxError, 0.25);
    EXPECT_EQ(st.maxX, 3);
    EXPECT_EQ(st.maxY, 7);
    EXPECT_EQ(st.maxChannel, 1);
    EXPECT_EQ(st.overThreshold, 11);
    EXPECT_DOUBLE_EQ(st.overThresholdPercent, 100.0 * 11 / 400);
    EXPECT_DOUBLE_EQ(st.meanError, (0.25 + 10.0 / 1024) / 400);
    const double rms = std::sqrt((0.0625 + 10.0 / (1024.0 * 1024)) / 400);
    EXPECT_NEAR(st.rmsError, rms, 1e-15);
    EXPECT_NEAR(st.psnr, 20 * std::log10(1 / rms), 1e-12);
    EXPECT_FALSE(st.pass()); // default: any value over 1e-6 fails
}

TEST(ImageDiff, VerdictFollowsIdiffRule) {
    Image a = constant(10, 10, 0.5f), b = a;
    for (int x = 0; x < 4; ++x) b.pixel(x, 0)[0] += 0.01f; // 4 of 400 values = 1% over 1e-3
    DiffThresholds t;
    t.fail = 1e-3;
    t.failPercent = 1.0;
    EXPECT_TRUE(diffImages(a, b, 4, t).pass()); // exactly P% is not "more than"
    t.failPercent = 0.99;
    const DiffStats st = diffImages(a, b, 4, t);
    EXPECT_TRUE(st.failedPercent);
    EXPECT_FALSE(st.pass());
    t.failPercent = 5;
    t.hardFail = 0.005; // 0.01 exceeds the hard limit even though few values fail
    const DiffStats hard = diffImages(a, b, 4, t);
    EXPECT_FALSE(hard.failedPercent);
    EXPECT_TRUE(hard.failedHard);
    EXPECT_FALSE(hard.pass());
}

TEST(ImageDiff, NanCountsAsInfiniteError) {
    Image a = constant(2, 2, 0.5f), b = a;
    b.pixel(1, 1)[2] = std::nanf("");
    DiffThresholds t;
    t.failPercent = 100;
    t.hardFail = 1e9;
    const DiffStats st = diffImages(a, b, 4, t);
    EXPECT_TRUE(std::isinf(st.maxError));
    EXPECT_EQ(st.maxX, 1);
    EXPECT_EQ(st.maxChannel, 2);
    EXPECT_TRUE(st.failedHard);
}

TEST(ImageDiff, ChannelsBeyondTheComparedOnesAreIgnored) {
    Image a = constant(3, 3, 0.5f), b = a;
    b.pixel(0, 0)[3] = 0; // alpha differs; a 3-channel comparison does not see it
    EXPECT_TRUE(diffImages(a, b, 3, {}).pass());
    EXPECT_FALSE(diffImages(a, b, 4, {}).pass());
}

TEST(ImageDiff, HeatMapColoursErrorsAndHasALegend) {
    Image a = constant(300, 40, 0.0f), b = a;
    b.pixel(10, 10)[0] = 0.5f; // the maximum: white
    b.pixel(20, 10)[1] = 0.25f; // half the scale: red
    const Image h = diffHeatMap(a, b, 4, 0.5);
    ASSERT_EQ(h.width, 300);
    ASSERT_GT(h.height, 40);
    EXPECT_FLOAT_EQ(h.pixel(10, 10)[0], 1.0f);
    EXPECT_FLOAT_EQ(h.pixel(10, 10)[2], 1.0f);
    EXPECT_FLOAT_EQ(h.pixel(20, 10)[0], 1.0f);
    EXPECT_FLOAT_EQ(h.pixel(20, 10)[1], 0.0f);
    EXPECT_FLOAT_EQ(h.pixel(0, 0)[0], 0.0f); // no error: black
    // The colour bar runs from black (left) to white (right) below the image.
    const int barY = 40 + 8;
    EXPECT_FLOAT_EQ(h.pixel(6, barY)[0], 0.0f);
    EXPECT_FLOAT_EQ(h.pixel(300 - 7, barY)[1], 1.0f);
    // Labels: white text pixels exist in the strip under the bar, at the left ("0") and the right end.
    auto whiteIn = [&](int x0, int x1) {
        int n = 0;
        for (int y = barY + 8; y < h.height; ++y)
            for (int x = x0; x < x1; ++x)
                if (h.pixel(x, y)[0] == 1 && h.pixel(x, y)[1] == 1 && h.pixel(x, y)[2] == 1) ++n;
        return n;
    };
    EXPECT_GT(whiteIn(0, 20), 0);
    EXPECT_GT(whiteIn(130, 170), 0);
    EXPECT_GT(whiteIn(280, 300), 0);
    // A narrow image still gets a legend wide enough for its labels.
    EXPECT_GE(diffHeatMap(constant(8, 8, 0), constant(8, 8, 0), 4, 1).width, 200);
}

TEST(ImageDiff, HeatColourRamp) {
    float c[3];
    heatColor(0, c);
    EXPECT_EQ(c[0] + c[1] + c[2], 0);
    heatColor(0.25, c);
    EXPECT_FLOAT_EQ(c[2], 1);
    EXPECT_FLOAT_EQ(c[0], 0);
    heatColor(0.75, c);
    EXPECT_FLOAT_EQ(c[0], 1);
    EXPECT_FLOAT_EQ(c[1], 1);
    EXPECT_FLOAT_EQ(c[2], 0);
    heatColor(7, c); // clamped
    EXPECT_FLOAT_EQ(c[2], 1);
}

} // namespace
} // namespace tetscan
