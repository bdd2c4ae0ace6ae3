// The static obstacle map of a GAP episode (paper §4.1, DESIGN §2): a 4-connected grid of free
// and blocked cells, plus loaders for fixed maps (MovingAI `.map` files and plain text grids)
// and the connectivity helper used for spawning.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace areq {

// A cell position. Row 0 is the top row; "up" is row - 1.
struct Cell {
  int row = 0;
  int col = 0;
  bool operator==(const Cell& other) const { return row == other.row && col == other.col; }
  bool operator!=(const Cell& other) const { return !(*this == other); }
};

class Grid {
 public:
  Grid() = default;
  // A grid of `rows` x `cols` free cells.
  Grid(int rows, int cols);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int num_cells() const { return rows_ * cols_; }
  int index(int row, int col) const { return row * cols_ + col; }
  int index(Cell c) const { return c.row * cols_ + c.col; }
  Cell cell(int index) const { return Cell{index / cols_, index % cols_}; }

  bool in_bounds(int row, int col) const {
    return row >= 0 && row < rows_ && col >= 0 && col < cols_;
  }
  // Off-grid cells count as blocked.
  bool blocked(int row, int col) const {
    return !in_bounds(row, col) || blocked_[static_cast<size_t>(index(row, col))] != 0;
  }
  bool blocked(Cell c) const { return blocked(c.row, c.col); }
  void set_blocked(int row, int col, bool value) {
    blocked_[static_cast<size_t>(index(row, col))] = value ? 1 : 0;
  }
  const std::vector<uint8_t>& blocked_cells() const { return blocked_; }
  int count_blocked() const;

  // One string per row, '#' blocked and '.' free (the episode-record format, DESIGN §2).
  std::vector<std::string> to_strings() const;

  bool operator==(const Grid& other) const {
    return rows_ == other.rows_ && cols_ == other.cols_ && blocked_ == other.blocked_;
  }

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<uint8_t> blocked_;
};

// Parses a map. Two formats are accepted:
//  - MovingAI: a header "type <name>", "height <H>", "width <W>", "map", then H rows of W
//    characters; '.', 'G' and 'S' are free, '@', 'O', 'T' and 'W' are blocked.
//  - plain text: rows of equal length; '.' free, '#', '@' and 'T' blocked. Blank lines at the end
//    are ignored.
// A malformed map throws std::invalid_argument naming `source`, the 1-based line and the problem.
Grid parse_map(const std::string& text, const std::string& source);

// Reads and parses a map file (see parse_map).
Grid load_map_file(const std::string& path);

// Rows as strings ('#' blocked, '.' free) back into a grid; throws on ragged rows or other chars.
Grid grid_from_strings(const std::vector<std::string>& rows, const std::string& source);

// The cell indices of the largest 4-connected component of free cells, in increasing order.
// Ties between equally large components go to the one containing the smallest cell index.
std::vector<int> largest_free_component(const Grid& grid);

}  // namespace areq
