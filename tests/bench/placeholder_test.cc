#include <gtest/gtest.h>
#include "bench/naive_observation.h"
namespace areq {
TEST(Astar, Trivial) { Grid g(3, 3); EXPECT_EQ(astar_distance(g, {0, 0}, {2, 2}), 4); }
}
