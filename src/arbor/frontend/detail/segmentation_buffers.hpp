#pragma once
// Internals of segmentation shared by segmentation.cpp (the BFS, the keep rules and the final
// labels) and segmentation_regroup.cpp (the second pass over the leftovers).
#include <cstdint>
#include <vector>

#include "arbor/frontend/scan_types.hpp"
#include "arbor/frontend/segmentation.hpp"

namespace arbor::frontend::detail {

/// Pixel-sized buffers kept between scans: allocating them afresh costs more in page faults than
/// the segmentation itself.
struct PixelBuffers {
  std::vector<std::int32_t> component, queue, final_of, slot, id_of;
};

/// The second pass (SegmentationConfig::merge_leftovers), on the pixels of the rejected components
/// ("leftovers"). They are grouped: two leftovers are in one group when they are in one component,
/// or within the merge window of each other at close ranges. A group that sees kept pixels within
/// the window at close ranges joins the kept component the most of its pixels see (ties: the lower
/// id); one that sees none is kept on its own when it passes the keep rule. Only first-pass
/// components attract, so the outcome does not depend on the order of the merges. Writes per pixel
/// into buffers.final_of the kept component it ends in (an id < kept.size()), kept.size() + group
/// for a group kept on its own, or -1; counts the merges and regroupings into stats.
void regroup_leftovers(const RangeImage& image, const std::vector<std::int32_t>& comp,
                       const std::vector<bool>& kept, const SegmentationConfig& config, PixelBuffers& buffers,
                       SegmentationStats& stats);

}  // namespace arbor::frontend::detail
