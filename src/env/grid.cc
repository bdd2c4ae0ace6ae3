// Grid storage, map-file parsing and connected components (DESIGN §2).
#include "env/grid.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace areq {

Grid::Grid(int rows, int cols)
    : rows_(rows), cols_(cols), blocked_(static_cast<size_t>(rows) * cols, 0) {
  if (rows <= 0 || cols <= 0) {
    throw std::invalid_argument("grid size must be positive, got " + std::to_string(rows) + "x" +
                                std::to_string(cols));
  }
}

int Grid::count_blocked() const {
  return static_cast<int>(std::count(blocked_.begin(), blocked_.end(), uint8_t{1}));
}

std::vector<std::string> Grid::to_strings() const {
  std::vector<std::string> out(static_cast<size_t>(rows_), std::string(cols_, '.'));
  for (int r = 0; r < rows_; ++r)
    for (int c = 0; c < cols_; ++c)
      if (blocked(r, c)) out[r][c] = '#';
  return out;
}

namespace {

std::string where(const std::string& source, int line) {
  return source + ":" + std::to_string(line) + ": ";
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

// Parses "key value" where value is a positive integer.
int header_int(const std::string& line, const std::string& key, const std::string& source,
               int line_no) {
  std::istringstream in(line);
  std::string word;
  long value = 0;
  if (!(in >> word) || word != key || !(in >> value) || value <= 0 || value > 100000) {
    throw std::invalid_argument(where(source, line_no) + "expected '" + key +
                                " <positive integer>', got '" + line + "'");
  }
  return static_cast<int>(value);
}

Grid parse_rows(const std::vector<std::string>& lines, size_t first, int rows, int cols,
                const std::string& source, bool moving_ai) {
  // Every row is there with its width before the grid is allocated: a MovingAI header can claim
  // up to 100000 x 100000 cells, and a file that holds fewer must not cost that memory.
  for (int r = 0; r < rows; ++r) {
    const int line_no = static_cast<int>(first) + r + 1;
    if (first + r >= lines.size()) {
      throw std::invalid_argument(where(source, line_no) + "expected " + std::to_string(rows) +
                                  " map rows, the file ends after " + std::to_string(r));
    }
    const std::string& line = lines[first + r];
    if (static_cast<int>(line.size()) != cols) {
      throw std::invalid_argument(where(source, line_no) + "row has " +
                                  std::to_string(line.size()) + " characters, expected " +
                                  std::to_string(cols));
    }
  }
  Grid grid(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const int line_no = static_cast<int>(first) + r + 1;
    const std::string& line = lines[first + r];
    for (int c = 0; c < cols; ++c) {
      const char ch = line[c];
      bool blocked = false;
      if (ch == '.') {
        blocked = false;
      } else if (ch == '@' || ch == 'T' || (!moving_ai && ch == '#') ||
                 (moving_ai && (ch == 'O' || ch == 'W'))) {
        blocked = true;
      } else if (moving_ai && (ch == 'G' || ch == 'S')) {
        blocked = false;
      } else {
        throw std::invalid_argument(where(source, line_no) + "unexpected character '" +
                                    std::string(1, ch) + "' in column " + std::to_string(c + 1) +
                                    (moving_ai ? " (expected one of . G S @ O T W)"
                                               : " (expected '.' free or '#', '@', 'T' blocked)"));
      }
      grid.set_blocked(r, c, blocked);
    }
  }
  return grid;
}

}  // namespace

Grid parse_map(const std::string& text, const std::string& source) {
  std::vector<std::string> lines = split_lines(text);
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos)
    lines.pop_back();
  if (lines.empty()) throw std::invalid_argument(source + ": the map is empty");

  if (lines[0].rfind("type", 0) == 0) {  // MovingAI
    if (lines.size() < 4) {
      throw std::invalid_argument(where(source, static_cast<int>(lines.size())) +
                                  "MovingAI header incomplete: expected type, height, width, map");
    }
    const int height = header_int(lines[1], "height", source, 2);
    const int width = header_int(lines[2], "width", source, 3);
    if (lines[3] != "map") {
      throw std::invalid_argument(where(source, 4) + "expected 'map', got '" + lines[3] + "'");
    }
    if (lines.size() > 4 + static_cast<size_t>(height)) {
      throw std::invalid_argument(where(source, 5 + height) + "extra line after " +
                                  std::to_string(height) + " map rows");
    }
    return parse_rows(lines, 4, height, width, source, /*moving_ai=*/true);
  }
  const int cols = static_cast<int>(lines[0].size());
  if (cols == 0) throw std::invalid_argument(where(source, 1) + "the first row is empty");
  return parse_rows(lines, 0, static_cast<int>(lines.size()), cols, source, /*moving_ai=*/false);
}

Grid load_map_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot open map file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_map(text.str(), path);
}

Grid grid_from_strings(const std::vector<std::string>& rows, const std::string& source) {
  if (rows.empty()) throw std::invalid_argument(source + ": grid has no rows");
  return parse_rows(rows, 0, static_cast<int>(rows.size()), static_cast<int>(rows[0].size()),
                    source, /*moving_ai=*/false);
}

std::vector<int> largest_free_component(const Grid& grid) {
  const int n = grid.num_cells();
  std::vector<int> label(static_cast<size_t>(n), -1);
  std::vector<int> queue;
  queue.reserve(static_cast<size_t>(n));
  int best_label = -1, best_size = 0, next_label = 0;
  static const int kDr[4] = {-1, 1, 0, 0};
  static const int kDc[4] = {0, 0, -1, 1};
  for (int start = 0; start < n; ++start) {
    if (label[start] >= 0 || grid.blocked(grid.cell(start))) continue;
    const int id = next_label++;
    queue.clear();
    queue.push_back(start);
    label[start] = id;
    for (size_t head = 0; head < queue.size(); ++head) {
      const Cell c = grid.cell(queue[head]);
      for (int d = 0; d < 4; ++d) {
        const int r = c.row + kDr[d], col = c.col + kDc[d];
        if (grid.blocked(r, col)) continue;
        const int idx = grid.index(r, col);
        if (label[idx] >= 0) continue;
        label[idx] = id;
        queue.push_back(idx);
      }
    }
    if (static_cast<int>(queue.size()) > best_size) {
      best_size = static_cast<int>(queue.size());
      best_label = id;
    }
  }
  std::vector<int> cells;
  cells.reserve(static_cast<size_t>(best_size));
  for (int i = 0; i < n; ++i)
    if (label[i] == best_label && best_label >= 0) cells.push_back(i);
  return cells;
}

}  // namespace areq
