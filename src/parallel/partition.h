// The paper's two image-space subdivisions (sections 3.2 and 3.3), as pure functions of work histograms:
// testable without MPI, and identical on every rank given the same (globally reduced) histograms.
#pragma once

#include "parallel/workload.h"
#include "render/scanline_renderer.h"

#include <functional>
#include <vector>

namespace tetscan {

// Horizontal subdivision: `parts` bands of whole scanlines of the image [0, width) x [0, height).
// The largest band work is minimal (an optimal bottleneck partition, not the greedy one), and among such
// partitions each cut is placed to split the remaining work as evenly as possible over the remaining
// parts. Regions are listed top to bottom, one per part; when parts > height some are empty
// (y0 == y1, placed at the bottom).
std::vector<Region> horizontalPartition(const BandWork &rows, int width, int height, int parts);

// One level of the recursive subdivision: region r is cut across rows (horizontal cut) or columns
// (vertical cut) into a first part for `first` ranks and a second for `second` ranks, at the position that
// minimises max(work1 / first, work2 / second); the orientation that balances better wins, horizontal on a tie
// (it keeps intra-scanline coherence, paper section 3.3). `rows` and `cols` are the histograms of region r.
struct RegionSplit {
    bool vertical = false;
    int at = 0;             // absolute row (horizontal cut) or column (vertical cut) where the second part starts
    double worstPerRank = 0; // max(work1 / first, work2 / second)
    Region firstPart, secondPart;
};
RegionSplit splitRegion(const Region &r, const BandWork &rows, const BandWork &cols, int first, int second);

// Rank counts of the two halves of a group of p ranks: floor(p/2) and ceil(p/2).
inline int firstHalf(int p) { return p / 2; }

// The whole recursive subdivision for `parts` ranks, computing the histograms of each region through
// `histograms` (in the MPI driver: from the triangles each rank holds after the previous level's exchange).
// Rank k gets result[k]; ranks are split into [lo, lo + floor(p/2)) for the first part and the rest for the second.
using HistogramSource = std::function<std::pair<AxisHistogram, AxisHistogram>(const Region &)>;
std::vector<Region> recursivePartition(const Region &whole, int parts, const HistogramSource &histograms,
                                       const WorkCoefficients &k);

} // namespace tetscan
