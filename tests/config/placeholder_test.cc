#include <gtest/gtest.h>
#include "config/scenario_loader.h"
namespace areq {
TEST(ScenarioLoader, DefaultLoads) { EXPECT_EQ(load_scenario("default").n_agents, 4); }
}
