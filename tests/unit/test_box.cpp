#include <gtest/gtest.h>

#include "tmtrack/core/box.hpp"

namespace tmtrack {
namespace {

TEST(Box, CentreIsTopLeftPlusHalfSize) {
  const Box b{10, 20, 30, 40};
  EXPECT_DOUBLE_EQ(b.centre().x, 25.0);
  EXPECT_DOUBLE_EQ(b.centre().y, 40.0);
}

TEST(Box, ValidRequiresFinitePositiveSize) {
  EXPECT_TRUE((Box{0, 0, 1, 1}.valid()));
  EXPECT_FALSE((Box{0, 0, 0, 1}.valid()));
  EXPECT_FALSE((Box{0, 0, -3, 1}.valid()));
  EXPECT_FALSE((Box{std::nan(""), 0, 3, 1}.valid()));
  EXPECT_FALSE((Box{0, 0, std::numeric_limits<double>::infinity(), 1}.valid()));
}

TEST(Box, ClipAndInside) {
  const cv::Size frame(100, 50);
  EXPECT_TRUE(inside(Box{0, 0, 100, 50}, frame));
  EXPECT_FALSE(inside(Box{-1, 0, 10, 10}, frame));
  const Box c = clip(Box{-5, 40, 20, 20}, frame);
  EXPECT_DOUBLE_EQ(c.x, 0.0);
  EXPECT_DOUBLE_EQ(c.y, 40.0);
  EXPECT_DOUBLE_EQ(c.width, 15.0);
  EXPECT_DOUBLE_EQ(c.height, 10.0);
}

TEST(Box, CentredAtKeepsSize) {
  const Box b = Box{0, 0, 10, 6}.centred_at({50, 50});
  EXPECT_EQ(b, (Box{45, 47, 10, 6}));
}

}  // namespace
}  // namespace tmtrack
