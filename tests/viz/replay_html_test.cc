// The offline HTML viewer page (viz/replay_html.h): the compiled-in template
// is viz/viewer.html, the episodes are embedded as JSON that parses back to the records, text
// cannot break out of the <script> element, and the page references nothing outside itself.
// (tests/viz/viewer_browser_test.py drives the page in a browser.)
#include "viz/replay_html.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "test_util.h"

namespace areq {
namespace {

using nlohmann::json;
using viz_test::contains;

size_t count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// The JSON text inside <script type="application/json" id="areq-data">.
json embedded_data(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"areq-data\">";
  const size_t b = page.find(open);
  EXPECT_NE(b, std::string::npos);
  const size_t e = page.find("</script>", b);
  return json::parse(page.substr(b + open.size(), e - b - open.size()));
}

std::vector<LoadedEpisode> two_episodes() {
  EpisodeRecord second = viz_test::hand_record();
  second.seed = 43;
  second.steps.pop_back();
  return {LoadedEpisode{viz_test::hand_record(), 1}, LoadedEpisode{second, 3}};
}

TEST(ReplayHtml, TheCompiledTemplateIsViewerHtml) {
  const std::string source =
      viz_test::read_text(std::string(AREQ_TEST_DATA_DIR) + "/../../src/viz/viewer.html");
  ASSERT_FALSE(source.empty());
  EXPECT_EQ(std::string(kViewerTemplate), source);
  EXPECT_EQ(count(source, kViewerDataPlaceholder), 1u);
}

TEST(ReplayHtml, EmbedsTheEpisodesAndThePalette) {
  const auto eps = two_episodes();
  ReplayHtmlOptions o;
  o.source = "x.jsonl";
  o.fov_agent = 1;
  const std::string page = viewer_html(eps, {0, 1}, o);
  EXPECT_EQ(count(page, kViewerDataPlaceholder), 0u);
  const json data = embedded_data(page);
  ASSERT_EQ(data["episodes"].size(), 2u);
  EXPECT_EQ(data["episodes"][1]["index"], 1);
  EXPECT_EQ(data["episodes"][1]["line"], 3);
  EXPECT_EQ(data["episodes"][0]["record"].dump(), to_json_line(eps[0].record));
  EXPECT_EQ(data["episodes"][1]["record"]["steps"].size(), 3u);
  EXPECT_EQ(data["fov"], 11);
  EXPECT_EQ(data["fov_agent"], 1);
  EXPECT_EQ(data["source"], "x.jsonl");
  EXPECT_EQ(data["palette"]["agents"][0], "#1f77b4");
  EXPECT_EQ(data["palette"]["agents"][1], to_hex(replay_palette()[kAgent0 + 1]));
  EXPECT_EQ(data["palette"]["goal"], to_hex(replay_palette()[kGoal]));

  const json one = embedded_data(viewer_html(eps, {1}, o));
  ASSERT_EQ(one["episodes"].size(), 1u);
  EXPECT_EQ(one["episodes"][0]["index"], 1);
}

TEST(ReplayHtml, TextCannotCloseTheScriptElement) {
  ReplayHtmlOptions o;
  o.title = "</script><script>alert(1)</script>";
  const std::string page = viewer_html(two_episodes(), {0}, o);
  EXPECT_EQ(count(page, "</script>"), count(kViewerTemplate, "</script>"));
  EXPECT_EQ(embedded_data(page)["title"], o.title);  // \u003c decodes back to '<'
}

TEST(ReplayHtml, ThePageIsSelfContained) {
  const std::string page = viewer_html(two_episodes(), {0, 1}, ReplayHtmlOptions{});
  for (const char* external : {"http://", "https://", "<script src", "<link", "@import", "url("})
    EXPECT_EQ(count(page, external), 0u) << external;
}

TEST(ReplayHtml, BadSelectionsAndOptionsNameTheValue) {
  const auto eps = two_episodes();
  try {
    viewer_html(eps, {2}, ReplayHtmlOptions{});
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "episode 2 does not exist (the file has 2)"));
  }
  ReplayHtmlOptions o;
  o.fov_agent = 5;
  EXPECT_THROW(viewer_html(eps, {0}, o), std::invalid_argument);
  EXPECT_THROW(viewer_html(eps, {}, ReplayHtmlOptions{}), std::invalid_argument);
}

TEST(ReplayHtml, WritesTheFileAtomically) {
  const auto dir = viz_test::temp_dir();
  const std::string path = (dir / "v.html").string();
  write_viewer_html(path, two_episodes(), {0, 1}, ReplayHtmlOptions{});
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_EQ(viz_test::read_text(path), viewer_html(two_episodes(), {0, 1}, ReplayHtmlOptions{}));
  EXPECT_THROW(write_viewer_html((dir / "none" / "v.html").string(), two_episodes(), {0},
                                 ReplayHtmlOptions{}),
               std::runtime_error);
}

}  // namespace
}  // namespace areq
