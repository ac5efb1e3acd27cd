#include <gtest/gtest.h>
TEST(Stub, Empty) {}
