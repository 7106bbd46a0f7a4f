// Table 5.1 as data, and the success criterion.
#include "afford/behaviours.hpp"

#include <gtest/gtest.h>

using namespace afford;

TEST(Behaviours, Table51) {
  const auto& t = table_5_1();
  ASSERT_EQ(t.size(), 7u);
  EXPECT_EQ(t[0].name, "turn-sharp-left");
  EXPECT_EQ(t[3].name, "move-forward");
  EXPECT_EQ(t[6].name, "turn-sharp-right");
  EXPECT_DOUBLE_EQ(t[3].v_left, 0.25);
  EXPECT_EQ(t[3].steps, 40);
  EXPECT_EQ(t[0].steps, 30);
  // Mirror symmetry of the table: left and right swap wheel speeds and the sign of d2.
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(t[i].v_left, t[6 - i].v_right);
    EXPECT_DOUBLE_EQ(t[i].thesis_d2, -t[6 - i].thesis_d2);
  }
  EXPECT_THROW(behaviour_named("fly"), std::invalid_argument);
  EXPECT_EQ(behaviour_named("turn-left").v_left, 0.15);
}

TEST(Behaviours, CriterionUsesSignedLateral) {
  const SuccessCriterion left{0.4, 0.3};
  EXPECT_TRUE(left.met(0.5, 0.35));
  EXPECT_FALSE(left.met(0.5, -0.35));  // went the wrong way
  EXPECT_FALSE(left.met(0.3, 0.35));   // not far enough
  const SuccessCriterion forward{0.64, 0.0};
  EXPECT_TRUE(forward.met(0.7, -0.2));  // no lateral requirement
  EXPECT_FALSE(forward.met(0.63, 0.0));
}
