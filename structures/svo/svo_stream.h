#pragma once
// The pointerless SVO read level by level (structures/svo/svo_layout.h): validation,
// the brick cursor and the file loader all go through one ByteLevelReader per level, so
// an SVO far larger than memory, held as spill files or as its structure file, is
// checked and decoded in a few buffers. Breadth-first order within a level is Morton
// order, so a depth-first walk reads every level front to back.
#include <filesystem>
#include <memory>

#include "common/byte_levels.h"
#include "structures/brick_cursor.h"
#include "structures/structure.h"

namespace ssv {

// The 32-bit level count word of the layout: the count itself below 2^32 - 1, else the
// saturated SVO_COUNT_SATURATED, the exact 64-bit count being the file header's.
uint32_t svo_count_word(uint64_t nodes);

// The level bytes of an SVO structure, held or streamed; for a held one they point into
// its words, so the structure must outlive them. Only for a validated structure.
ByteLevels svo_level_view(const Structure& s);

// Throws FormatError unless every level holds the bytes its count says, no node is
// empty, each level's children are the next level's nodes and the last level's the
// voxels. One sequential pass per level.
void validate_svo(const Structure& s);

std::unique_ptr<BrickCursor> open_svo_cursor(const Structure& s);

// The loader's streamed path (structure_file.cpp): the file header already parsed into
// `info`, the buffer of `words` words at byte `body_offset`. Checks the checksum in one
// pass and validates, reading the level bytes through buffers only; throws FormatError
// naming the file.
Structure load_streamed_svo(const std::filesystem::path& path, StructureInfo info, uint64_t body_offset, uint64_t words);

}  // namespace ssv
