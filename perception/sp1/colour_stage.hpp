// The colour-model classifier (paper section 3.1.2; perception/colour_model) as the SP1 node's
// ColourStage (DESIGN.md section 1: SP1 writes colour-model cost cells): the left BGR image as
// grabbed, the latest pose, cells of source kColour in the local frame. The world model's
// obstacles in the ground trapezoid are not known to SP1 yet, so learning is only blocked by
// turning and standing still (docs/sp1-nodes.md).
#pragma once

#include "perception/colour_model/colour_classifier.hpp"
#include "perception/sp1/sp1_node.hpp"

namespace traverse::perception {

class ClassifierColourStage final : public ColourStage {
 public:
  explicit ClassifierColourStage(ColourClassifier& classifier) : classifier_(&classifier) {}

  bool process(const drivers::camera::Image& bgr, const msg::LocalPose& pose, std::int64_t stamp_ns,
               msg::CostCellBatch& out) override {
    if (bgr.format != drivers::camera::PixelFormat::kBgr8)
      return false;
    last_ = classifier_->process(BgrView{bgr.data, bgr.width, bgr.height, bgr.stride}, pose, false,
                                 stamp_ns, out);
    return last_.ok;
  }
  const ColourFrameReport& last_report() const { return last_; }

 private:
  ColourClassifier* classifier_;
  ColourFrameReport last_;
};

}  // namespace traverse::perception
