// The GIF replay (viz/replay_gif.h, replay_raster.h, gif_writer.h): the file
// decodes with giflib's reader to one frame per time step, with the expected colours at known
// cells of a hand-built episode, the frame delays and the loop extension.
#include "viz/replay_gif.h"

#include <gif_lib.h>
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <stdexcept>

#include "test_util.h"
#include "viz/bitmap_font.h"
#include "viz/gif_writer.h"

namespace areq {
namespace {

using viz_test::contains;

struct GifDeleter {
  void operator()(GifFileType* g) const {
    int err = 0;
    DGifCloseFile(g, &err);
  }
};
using GifPtr = std::unique_ptr<GifFileType, GifDeleter>;

GifPtr read_gif(const std::string& path) {
  int err = 0;
  GifFileType* g = DGifOpenFileName(path.c_str(), &err);
  if (g == nullptr) throw std::runtime_error("cannot open " + path);
  GifPtr p(g);
  if (DGifSlurp(g) != GIF_OK) throw std::runtime_error("cannot decode " + path);
  return p;
}

// The RGB colour of pixel (x, y) of frame `i`.
Rgb colour_at(const GifFileType* g, int i, int x, int y) {
  const SavedImage& im = g->SavedImages[i];
  const ColorMapObject* map = im.ImageDesc.ColorMap ? im.ImageDesc.ColorMap : g->SColorMap;
  const GifByteType index = im.RasterBits[static_cast<size_t>(y) * g->SWidth + x];
  const GifColorType c = map->Colors[index];
  return Rgb{c.Red, c.Green, c.Blue};
}

const Rgb& pal(int colour) { return replay_palette()[static_cast<size_t>(colour)]; }

class ReplayGif : public ::testing::Test {
 protected:
  void SetUp() override {
    record = viz_test::hand_record();
    options.style.cell = 8;
    options.style.trail = 2;
    options.delay_ms = 200;
    options.last_delay_ms = 1500;
    path = (viz_test::temp_dir() / "replay.gif").string();
  }
  // Pixel (dx, dy) of grid cell (row, col) in frame t, in the layout of this record and style.
  Rgb at(const GifFileType* g, int t, int row, int col, int dx, int dy) {
    const FrameLayout l = frame_layout(record, episode_frames(record), options.style);
    return colour_at(g, t, l.x(col) + dx, l.y(row) + dy);
  }
  EpisodeRecord record;
  ReplayGifOptions options;
  std::string path;
};

TEST_F(ReplayGif, LayoutPutsTheStatusLineAboveTheGrid) {
  const FrameLayout l = frame_layout(record, episode_frames(record), options.style);
  // The longest status line, "T 3/4 R -2 C 1 G 1/3", has 20 glyphs of 3 px + 1 px spacing at
  // scale 2: 20 * 8 - 2 = 158 px, plus 6 px padding each side = 170 px (wider than 7 * 8).
  EXPECT_EQ(l.width, 170);
  EXPECT_EQ(l.grid_y, 5 * 2 + 2 * 6);
  EXPECT_EQ(l.height, 22 + 6 * 8);
  EXPECT_EQ(l.grid_x, (170 - 56) / 2);
  EXPECT_EQ(status_line(episode_frames(record)[3], 4, 3), "T 3/4 R -2 C 1 G 1/3");
}

TEST_F(ReplayGif, DecodesToOneFramePerStepWithTheExpectedColours) {
  write_replay_gif(record, path, options);
  GifPtr gif = read_gif(path);
  const GifFileType* g = gif.get();
  ASSERT_EQ(g->ImageCount, 5);  // t = 0 .. 4
  EXPECT_EQ(g->SWidth, 170);
  EXPECT_EQ(g->SHeight, 70);

  // t = 0: agents at their starts, every goal, walls and free cells, grid lines.
  EXPECT_EQ(at(g, 0, 1, 1, 1, 1), pal(kAgent0));
  EXPECT_EQ(at(g, 0, 4, 5, 1, 1), pal(kAgent0 + 1));
  EXPECT_EQ(at(g, 0, 0, 0, 3, 3), pal(kWall));
  EXPECT_EQ(at(g, 0, 2, 3, 3, 3), pal(kWall));
  EXPECT_EQ(at(g, 0, 3, 2, 3, 3), pal(kFree));
  EXPECT_EQ(at(g, 0, 3, 2, 7, 3), pal(kGridLine));  // the cell's right edge
  for (const Cell& goal : record.goals) EXPECT_EQ(at(g, 0, goal.row, goal.col, 4, 4), pal(kGoal));
  EXPECT_EQ(at(g, 0, 1, 3, 1, 1), pal(kFree));  // a goal is an inset square

  // t = 1: agent 0 moved right; its old cell shows its trail.
  EXPECT_EQ(at(g, 1, 1, 2, 1, 1), pal(kAgent0));
  EXPECT_EQ(at(g, 1, 1, 1, 4, 4), pal(kTrail0));
  EXPECT_EQ(at(g, 1, 1, 1, 1, 1), pal(kFree));
  EXPECT_EQ(at(g, 1, 4, 4, 1, 1), pal(kAgent0 + 1));
  EXPECT_EQ(at(g, 1, 4, 5, 4, 4), pal(kTrail0 + 1));

  // t = 3: agent 0 stands on goal 0's cell (collected at t=2) and collided: a red frame.
  EXPECT_EQ(at(g, 3, 1, 3, 1, 1), pal(kCollision));
  EXPECT_EQ(at(g, 3, 1, 3, 3, 3), pal(kAgent0));
  EXPECT_EQ(at(g, 2, 1, 3, 1, 1), pal(kAgent0));  // no collision at t=2

  // t = 4: goal 2 collected (agent 1 on it), goal 1 still there, goal 0's cell now only trail.
  EXPECT_EQ(at(g, 4, 2, 4, 1, 1), pal(kAgent0 + 1));
  EXPECT_EQ(at(g, 4, 4, 1, 4, 4), pal(kGoal));
  EXPECT_EQ(at(g, 4, 1, 3, 4, 4), pal(kTrail0));
  EXPECT_EQ(at(g, 4, 1, 1, 4, 4), pal(kFree));  // trail 2: frames 2 and 3 only

  // The status line differs between frames ("T 0/4 ..." vs "T 1/4 ...").
  int text0 = 0, differ = 0;
  for (int y = 0; y < 22; ++y)
    for (int x = 0; x < g->SWidth; ++x) {
      text0 += colour_at(g, 0, x, y) == pal(kText);
      differ += !(colour_at(g, 0, x, y) == colour_at(g, 1, x, y));
    }
  EXPECT_GT(text0, 100);
  EXPECT_GT(differ, 0);

  // Delays 20 cs, the last 150 cs; the NETSCAPE2.0 loop extension comes before frame 0.
  for (int i = 0; i < 5; ++i) {
    GraphicsControlBlock gcb;
    ASSERT_EQ(DGifSavedExtensionToGCB(const_cast<GifFileType*>(g), i, &gcb), GIF_OK);
    EXPECT_EQ(gcb.DelayTime, i == 4 ? 150 : 20) << i;
  }
  bool loop = false;
  const SavedImage& first = g->SavedImages[0];
  for (int k = 0; k < first.ExtensionBlockCount; ++k) {
    const ExtensionBlock& b = first.ExtensionBlocks[k];
    loop |= b.Function == APPLICATION_EXT_FUNC_CODE && b.ByteCount == 11 &&
            std::memcmp(b.Bytes, "NETSCAPE2.0", 11) == 0;
  }
  EXPECT_TRUE(loop);
}

TEST_F(ReplayGif, FieldOfViewTintsTheWindowAroundTheAgent) {
  options.style.fov = 3;  // radius 1
  options.style.fov_agent = 1;
  write_replay_gif(record, path, options);
  GifPtr gif = read_gif(path);
  const GifFileType* g = gif.get();
  // t = 0: agent 1 at (4,5): rows 3..5, columns 4..6.
  EXPECT_EQ(at(g, 0, 3, 4, 3, 3), pal(kFreeFov));
  EXPECT_EQ(at(g, 0, 5, 6, 3, 3), pal(kWallFov));
  EXPECT_EQ(at(g, 0, 3, 4, 0, 0), pal(kFovBorder));  // the window's top-left corner
  EXPECT_EQ(at(g, 0, 2, 5, 3, 3), pal(kFree));       // outside
  EXPECT_EQ(at(g, 0, 3, 3, 3, 3), pal(kFree));       // outside
  EXPECT_EQ(at(g, 0, 1, 1, 1, 1), pal(kAgent0));
  // t = 4: agent 1 at (2,4): the window follows it.
  EXPECT_EQ(at(g, 4, 3, 3, 3, 3), pal(kFreeFov));
  EXPECT_EQ(at(g, 4, 4, 4, 3, 3), pal(kFree));
}

TEST_F(ReplayGif, BadOptionsNameTheValue) {
  auto msg = [&] {
    try {
      write_replay_gif(record, path, options);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  options.style.fov_agent = 2;
  EXPECT_TRUE(contains(msg(), "field-of-view agent 2 does not exist: the episode has agents 0..1"));
  options.style.fov_agent = -1;
  options.style.fov = 10;
  EXPECT_TRUE(contains(msg(), "field of view 10 is not an odd number"));
  options.style.fov = 11;
  options.style.cell = 1;
  EXPECT_TRUE(contains(msg(), "cell size 1 px is not in 2..64"));
  options.style.cell = 8;
  options.delay_ms = 0;
  EXPECT_TRUE(contains(msg(), "frame delay 0 ms"));
}

TEST(GifWriter, WritesAtomicallyAndNamesTheFileOnFailure) {
  const auto dir = viz_test::temp_dir();
  IndexedImage a(4, 3, 1), b(4, 3, 2);
  b.set(3, 2, 0);
  write_gif((dir / "two.gif").string(), {{0, 0, 0}, {255, 0, 0}, {0, 0, 255}}, {{&a, 7}, {&b, 9}});
  EXPECT_FALSE(std::filesystem::exists(dir / "two.gif.tmp"));
  GifPtr gif = read_gif((dir / "two.gif").string());
  ASSERT_EQ(gif->ImageCount, 2);
  EXPECT_EQ(colour_at(gif.get(), 0, 0, 0), (Rgb{255, 0, 0}));
  EXPECT_EQ(colour_at(gif.get(), 1, 0, 0), (Rgb{0, 0, 255}));
  EXPECT_EQ(colour_at(gif.get(), 1, 3, 2), (Rgb{0, 0, 0}));
  EXPECT_EQ(gif->SColorMap->ColorCount, 4);  // 3 colours padded to a power of two

  try {
    write_gif((dir / "no_such_dir" / "x.gif").string(), {{0, 0, 0}, {9, 9, 9}}, {{&a, 1}});
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "no_such_dir/x.gif.tmp"));
  }
  EXPECT_THROW(write_gif((dir / "x.gif").string(), {{0, 0, 0}}, {{&a, 1}}),
               std::invalid_argument);  // colour 1 is outside a one-colour palette
}

TEST(BitmapFont, DrawsTheGlyphBits) {
  IndexedImage img(8, 5, 0);
  draw_text(img, 0, 0, "1-", 1, 9);
  // "1" = 010 110 010 010 111, then one blank column, then "-" = row 2 only.
  const char* want[] = {".#......", "##......", ".#..###.", ".#......", "###....."};
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(img.at(x, y) == 9, want[y][x] == '#') << x << "," << y;
  EXPECT_EQ(text_width("1-", 1), 7);
  EXPECT_EQ(text_width("T 1", 2), 3 * 8 - 2);
  EXPECT_THROW(draw_text(img, 0, 0, "x", 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace areq
