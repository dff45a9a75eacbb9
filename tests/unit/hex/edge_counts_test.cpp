#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "dualblock/hex/edge_counts.h"
#include "hex_test_util.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

// Every block's parallel edges have one count; counts are >= 1.
void expect_consistent(const BlockStructure& blocks, const EdgeCounts& counts) {
  ASSERT_EQ(counts.count.size(), blocks.edges.size());
  const auto per_block = block_edge_indices(blocks);
  ASSERT_TRUE(per_block.ok());
  for (const auto& edges : *per_block)
    for (int axis = 0; axis < 3; ++axis)
      for (int k = 1; k < 4; ++k) {
        EXPECT_EQ(counts.count[edges[4 * axis]], counts.count[edges[4 * axis + k]]);
        EXPECT_EQ(counts.chord[edges[4 * axis]], counts.chord[edges[4 * axis + k]]);
      }
  for (std::uint32_t c : counts.count) EXPECT_GE(c, 1u);
}

TEST(EdgeCounts, FixedCountOnEightBlocks) {
  const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  ASSERT_EQ(pb->blocks.blocks.size(), 8u);
  EdgeCountOptions options;
  options.cells = 3;
  const auto counts = compute_edge_counts(pb->blocks, straight_edge_lengths(pb->blocks), options);
  ASSERT_TRUE(counts.ok()) << counts.error().message;
  expect_consistent(pb->blocks, *counts);
  for (std::uint32_t c : counts->count) EXPECT_EQ(c, 3u);
  // 2x2x2 blocks: per axis, one chord per layer of blocks.
  EXPECT_EQ(counts->num_chords, 6u);
}

TEST(EdgeCounts, SizeDrivenCountsFollowTheChordMeanLength) {
  const auto pb = plane_blocks(4, {{{0.5}, {0.5}, {0.5}}});
  const BlockStructure& blocks = pb->blocks;
  ASSERT_EQ(blocks.blocks.size(), 1u);
  const auto per_block = block_edge_indices(blocks);
  ASSERT_TRUE(per_block.ok());
  // Lengths chosen per axis: i edges 1, 1, 1, 1.4 (mean 1.1), j edges 2, k edges 0.26.
  std::vector<double> lengths(blocks.edges.size(), 0);
  const auto& e = (*per_block)[0];
  for (int k = 0; k < 4; ++k) lengths[e[k]] = k == 3 ? 1.4 : 1.0;
  for (int k = 4; k < 8; ++k) lengths[e[k]] = 2.0;
  for (int k = 8; k < 12; ++k) lengths[e[k]] = 0.26;
  EdgeCountOptions options;
  options.size = 0.5;
  const auto counts = compute_edge_counts(blocks, lengths, options);
  ASSERT_TRUE(counts.ok()) << counts.error().message;
  expect_consistent(blocks, *counts);
  EXPECT_EQ(counts->num_chords, 3u);
  EXPECT_EQ(counts->count[e[0]], 2u);  // round(1.1 / 0.5) = round(2.2)
  EXPECT_EQ(counts->count[e[4]], 4u);  // 2 / 0.5
  EXPECT_EQ(counts->count[e[8]], 1u);  // round(0.52)
  // A size far above every length still gives one cell.
  options.size = 100.0;
  const auto coarse = compute_edge_counts(blocks, lengths, options);
  ASSERT_TRUE(coarse.ok());
  for (std::uint32_t c : coarse->count) EXPECT_EQ(c, 1u);
}

TEST(EdgeCounts, SizeDrivenOnRealLengths) {
  const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  const auto lengths = straight_edge_lengths(pb->blocks);
  EdgeCountOptions options;
  options.size = 0.1;
  const auto counts = compute_edge_counts(pb->blocks, lengths, options);
  ASSERT_TRUE(counts.ok());
  expect_consistent(pb->blocks, *counts);
  std::vector<double> sum(counts->num_chords, 0);
  std::vector<int> members(counts->num_chords, 0);
  for (std::size_t i = 0; i < lengths.size(); ++i) sum[counts->chord[i]] += lengths[i], ++members[counts->chord[i]];
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    const std::uint32_t c = counts->chord[i];
    EXPECT_EQ(counts->count[i], std::max(1.0, std::round(sum[c] / members[c] / 0.1)));
  }
}

TEST(EdgeCounts, BadOptionsAreErrors) {
  const auto pb = plane_blocks(4, {{{0.5}, {0.5}, {0.5}}});
  const auto lengths = straight_edge_lengths(pb->blocks);
  EdgeCountOptions none;
  EXPECT_FALSE(compute_edge_counts(pb->blocks, lengths, none).ok());
  EdgeCountOptions both;
  both.size = 0.1;
  both.cells = 2;
  EXPECT_FALSE(compute_edge_counts(pb->blocks, lengths, both).ok());
  EdgeCountOptions zero;
  zero.cells = 0;
  EXPECT_FALSE(compute_edge_counts(pb->blocks, lengths, zero).ok());
  EdgeCountOptions negative;
  negative.size = -1.0;
  EXPECT_FALSE(compute_edge_counts(pb->blocks, lengths, negative).ok());
  EdgeCountOptions good;
  good.cells = 2;
  EXPECT_FALSE(compute_edge_counts(pb->blocks, {1.0}, good).ok());  // wrong number of lengths
}

}  // namespace
