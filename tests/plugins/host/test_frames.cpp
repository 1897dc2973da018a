#include "frames.h"

#include <facerelight/error.h>

#include <gtest/gtest.h>

using namespace facerelight;
using namespace facerelight::host;

TEST(Frames, RangesAsOiiotool)
{
    EXPECT_EQ(parse_frame_range("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
    EXPECT_EQ(parse_frame_range("1-10x3"), (std::vector<int>{1, 4, 7, 10}));
    EXPECT_EQ(parse_frame_range("1,5,9"), (std::vector<int>{1, 5, 9}));
    EXPECT_EQ(parse_frame_range("1-3,7,10-14x2"), (std::vector<int>{1, 2, 3, 7, 10, 12, 14}));
    EXPECT_EQ(parse_frame_range("-2-1"), (std::vector<int>{-2, -1, 0, 1}));
    EXPECT_EQ(parse_frame_range("42"), (std::vector<int>{42}));
    for (const char* bad : {"", "a", "1-", "5-1", "1-10x0", "1-10x", "1,,2", "1-3y2"})
        EXPECT_THROW(parse_frame_range(bad), Error) << bad;
}

TEST(Frames, PatternsAsOiiotool)
{
    EXPECT_EQ(substitute_frame("plate.#.exr", 7), "plate.0007.exr");
    EXPECT_EQ(substitute_frame("plate.####.exr", 7), "plate.0000000000000007.exr");  // 4 per #
    EXPECT_EQ(substitute_frame("plate.@@@.exr", 7), "plate.007.exr");
    EXPECT_EQ(substitute_frame("plate.%04d.exr", 12), "plate.0012.exr");
    EXPECT_EQ(substitute_frame("plate.%d.exr", 12), "plate.12.exr");
    EXPECT_EQ(substitute_frame("a#b@c", 3), "a0003b3c");
    EXPECT_EQ(substitute_frame("plain.exr", 3), "plain.exr");
    EXPECT_EQ(substitute_frame("100%.exr", 3), "100%.exr");
    EXPECT_TRUE(has_frame_pattern("x.#.exr"));
    EXPECT_TRUE(has_frame_pattern("x.%05d.exr"));
    EXPECT_FALSE(has_frame_pattern("x.exr"));
    EXPECT_FALSE(has_frame_pattern("100%.exr"));
}

#include "farm.h"

TEST(Farm, ChunksAreConsecutiveFramesOfTheList)
{
    const auto c = chunk_frames({1, 2, 3, 4, 5, 6, 7}, 3);
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[0], (std::vector<int>{1, 2, 3}));
    EXPECT_EQ(c[2], (std::vector<int>{7}));
    EXPECT_EQ(chunk_frames({5, 9}, 10).size(), 1u);
    EXPECT_EQ(chunk_frames({1, 2}, 0).size(), 2u);  // chunk < 1 means 1
}
