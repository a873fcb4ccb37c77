// Fast NMS against hand-computed cases (the official Detect.fast_nms semantics).
#include <gtest/gtest.h>

#include <vector>

#include "objrecon/segment_dnn/fast_nms.hpp"

namespace sd = objrecon::segment_dnn;

namespace {

struct Case {
  std::vector<sd::Box> boxes;
  std::vector<float> conf;  // N x C
  int classes = 3;
  [[nodiscard]] sd::MatrixView view() const { return {conf.data(), static_cast<int>(boxes.size()), classes}; }
  void add(const sd::Box& b, std::vector<float> scores) {
    boxes.push_back(b);
    conf.insert(conf.end(), scores.begin(), scores.end());
  }
};

}  // namespace

TEST(FastNms, SuppressedBoxesStillSuppress) {
  // IoU(A, B) = 0.8 / 1.2 = 0.667 > 0.5: B goes. IoU(A, C) = 1/3, IoU(B, C) = 0.7 / 1.3 = 0.538:
  // traditional NMS would keep C (B is gone), Fast NMS drops it. D overlaps nothing.
  Case c;
  c.add({0.0f, 0, 1.0f, 1}, {0.0f, 0.9f, 0.01f});  // A
  c.add({0.2f, 0, 1.2f, 1}, {0.0f, 0.8f, 0.01f});  // B
  c.add({0.5f, 0, 1.5f, 1}, {0.0f, 0.7f, 0.01f});  // C
  c.add({3.0f, 3, 4.0f, 4}, {0.0f, 0.6f, 0.01f});  // D
  const auto d = sd::fast_nms(c.boxes, c.view());
  // Class 1: A, D. Class 2 (scores 0.01, not thresholded again; ties in prior order): A, D.
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[0].prior, 0);
  EXPECT_EQ(d[0].class_index, 0);
  EXPECT_FLOAT_EQ(d[0].score, 0.9f);
  EXPECT_EQ(d[1].prior, 3);
  EXPECT_EQ(d[1].class_index, 0);
  EXPECT_EQ(d[2].prior, 0);
  EXPECT_EQ(d[2].class_index, 1);
  EXPECT_FLOAT_EQ(d[2].score, 0.01f);
  EXPECT_EQ(d[3].prior, 3);
  EXPECT_EQ(d[3].class_index, 1);
  EXPECT_FLOAT_EQ(d[0].box.x2, 1.0f);
}

TEST(FastNms, ThresholdIsInclusive) {
  // IoU exactly 0.5 is kept (iou_max <= thresh): [0,0,3,1] and [1,0,3,1]... IoU = 2/3; use
  // [0,0,2,1] and [0,0,1,1]: IoU = 1/2.
  Case c;
  c.add({0, 0, 2, 1}, {0.0f, 0.9f, 0.0f});
  c.add({0, 0, 1, 1}, {0.0f, 0.8f, 0.0f});
  auto d = sd::fast_nms(c.boxes, c.view());
  // Class 2 scores are 0 but both are candidates: ranked, and kept as well.
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[0].prior, 0);
  EXPECT_EQ(d[1].prior, 1);
  sd::NmsParams p;
  p.nms_thresh = 0.49f;
  d = sd::fast_nms(c.boxes, c.view(), p);
  ASSERT_EQ(d.size(), 2u);  // one per class
  EXPECT_EQ(d[0].prior, 0);
  EXPECT_EQ(d[0].class_index, 0);
  EXPECT_EQ(d[1].prior, 0);  // class 2 ties at 0: the lower prior ranks first and suppresses the other
  EXPECT_EQ(d[1].class_index, 1);
}

TEST(FastNms, CandidatesNeedABestScoreAboveConfThresh) {
  Case c;
  c.add({0, 0, 1, 1}, {0.95f, 0.05f, 0.0f});   // best non-background = 0.05: not > 0.05
  c.add({2, 2, 3, 3}, {0.0f, 0.02f, 0.06f});   // candidate (class 2), also ranked for class 1
  c.add({4, 4, 5, 5}, {0.9f, 0.04f, 0.01f});   // background does not count
  const auto d = sd::fast_nms(c.boxes, c.view());
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].prior, 1);
  EXPECT_EQ(d[0].class_index, 1);
  EXPECT_FLOAT_EQ(d[0].score, 0.06f);
  EXPECT_EQ(d[1].prior, 1);
  EXPECT_EQ(d[1].class_index, 0);
  EXPECT_FLOAT_EQ(d[1].score, 0.02f);
  Case none;
  none.add({0, 0, 1, 1}, {1.0f, 0.0f, 0.0f});
  EXPECT_TRUE(sd::fast_nms(none.boxes, none.view()).empty());
}

TEST(FastNms, TiesKeepPriorOrderThenClassOrder) {
  Case c;
  c.add({5, 5, 6, 6}, {0.0f, 0.3f, 0.3f});
  c.add({0, 0, 1, 1}, {0.0f, 0.3f, 0.3f});
  c.add({2, 2, 3, 3}, {0.0f, 0.5f, 0.1f});
  const auto d = sd::fast_nms(c.boxes, c.view());
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(d[0].prior, 2);  // 0.5
  // Four at 0.3: class 1 rank 0 (prior 0), class 1 rank 1 (prior 1), class 2 (prior 0), class 2 (prior 1).
  EXPECT_EQ(d[1].prior, 0);
  EXPECT_EQ(d[1].class_index, 0);
  EXPECT_EQ(d[2].prior, 1);
  EXPECT_EQ(d[2].class_index, 0);
  EXPECT_EQ(d[3].prior, 0);
  EXPECT_EQ(d[3].class_index, 1);
  EXPECT_EQ(d[4].prior, 1);
  EXPECT_EQ(d[4].class_index, 1);
  EXPECT_EQ(d[5].prior, 2);
  EXPECT_FLOAT_EQ(d[5].score, 0.1f);
}

TEST(FastNms, TopKPerClassAndMaxDetections) {
  Case c;
  c.classes = 2;
  c.add({0, 0, 1, 1}, {0.0f, 0.7f});
  c.add({2, 0, 3, 1}, {0.0f, 0.9f});
  c.add({4, 0, 5, 1}, {0.0f, 0.8f});
  c.add({4.1f, 0, 5.1f, 1}, {0.0f, 0.85f});  // overlaps prior 2 (IoU 0.9/1.1)
  sd::NmsParams p;
  p.top_k = 2;  // class 1 ranks 1 (0.9), 3 (0.85): the rest never enter
  auto d = sd::fast_nms(c.boxes, c.view(), p);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].prior, 1);
  EXPECT_EQ(d[1].prior, 3);
  p.top_k = 3;  // now prior 2 (0.8) enters and is suppressed by prior 3
  d = sd::fast_nms(c.boxes, c.view(), p);
  ASSERT_EQ(d.size(), 2u);
  p.top_k = 200;
  d = sd::fast_nms(c.boxes, c.view(), p);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[2].prior, 0);
  p.max_num_detections = 1;
  d = sd::fast_nms(c.boxes, c.view(), p);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].prior, 1);
}

TEST(FastNms, DegenerateBoxesAreSuppressedLikeTorch) {
  // Two identical zero-area boxes: IoU 0/0 = NaN; torch.max propagates it and NaN <= t is false.
  Case c;
  c.classes = 2;
  c.add({1, 1, 1, 1}, {0.0f, 0.9f});
  c.add({1, 1, 1, 1}, {0.0f, 0.8f});
  const auto d = sd::fast_nms(c.boxes, c.view());
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].prior, 0);
}

TEST(FastNms, RejectsBadInput) {
  Case c;
  c.add({0, 0, 1, 1}, {0.0f, 0.9f, 0.0f});
  sd::NmsParams p;
  p.top_k = 0;
  EXPECT_THROW((void)sd::fast_nms(c.boxes, c.view(), p), std::invalid_argument);
  EXPECT_THROW((void)sd::fast_nms({}, c.view()), std::invalid_argument);
}
