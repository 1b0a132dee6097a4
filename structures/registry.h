#pragma once
// The format registry: the one list of structures. Each structure lives in
// structures/<name>/ and describes itself there in one FormatEntry (its
// <name>_register.cpp); structures/registry_list.h adds it with one line. The command
// line, the sweep configs, the encoder glue, the decoder, verify, both tracers, the GL
// program assembly, `ssvdag formats` and the typed tests iterate this registry, so
// adding a structure edits no list anywhere else (docs/adding-a-structure.md).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "builders/reduce/reduce.h"
#include "structures/brick_cursor.h"
#include "structures/encode.h"
#include "structures/structure.h"

namespace ssv {

namespace rt {
struct SsvRay;
struct SsvHit;
}  // namespace rt
struct SplatCamera;
struct SplatScratch;
struct SplatBoxes;

// The graph of the one reduction (builders/reduce) that a structure is encoded from. A
// structure that merges more (a larger symmetry group, say) reduces one of these further
// inside its own encoder.
enum class SourceGraph : uint8_t {
  kSvoStream,   // the pointerless SVO bytes
  kPlain,       // identical subtrees merged (PlainDag)
  kReflective,  // subtrees equal up to one of the 8 reflections merged (SymDag)
  kTree,        // the unmerged tree (PlainDag with every node distinct)
};
const char* source_graph_name(SourceGraph g);

// Which encoding options a structure reads; the others are fixed for it (and not
// swept, not recorded). `matching` is the reflective graph's matching mode.
struct FormatOptions {
  bool matching = false;
  bool ordering = false;
  bool compaction = false;
  bool leaf_size = false;
};

using EncodeFn = Structure (*)(const Reducer::Result& graphs, const EncodeInput& in, const EncodeOptions& opt);
using ValidateFn = void (*)(const Structure& s);
using CursorFn = std::unique_ptr<BrickCursor> (*)(const Structure& s);
// Traces rays[i] into out[i] through the generic traversal (raytrace/cpu/traversal.h),
// each from time tstart[i] (a beam pass's start: no hit before it) or, when tstart is
// null, from the grid entry.
using TraceFn = void (*)(const Structure& s, std::span<const rt::SsvRay> rays, rt::SsvHit* out, const float* tstart);
// The beam pass's marked coarse cells (raytrace/shaders/beam.h) at depth `depth` (2^depth
// cells per axis, depth <= levels - 2): the non-empty nodes of that depth, dilated by one
// cell, in the bitmap layout beam.h reads.
using OccupancyFn = std::vector<uint32_t> (*)(const Structure& s, int depth);
// The splat pass (raytrace/cpu/splat.h): the start times of a camera's primary rays, for
// the image rows [y_begin, y_end).
using SplatFn = void (*)(const Structure& s, const SplatCamera& c, std::span<const rt::SsvRay> rays, int y_begin, int y_end,
                         SplatScratch& scratch, std::span<float> start);
// The boxes of the structure's nodes that the splat pass fills (raytrace/cpu/splat.h).
using SplatBoxesFn = SplatBoxes (*)(const Structure& s);
// A format's tracer: all compiled from the generic sources for its traits
// (`trace_with<Traits>`); null for a storage-only structure.
struct Tracer {
  TraceFn rays = nullptr;
  OccupancyFn occupancy = nullptr;
  SplatFn splat = nullptr;
  SplatBoxesFn splat_boxes = nullptr;
  constexpr Tracer() = default;
  constexpr Tracer(std::nullptr_t) {}
  constexpr Tracer(TraceFn r, OccupancyFn o, SplatFn p, SplatBoxesFn b) : rays(r), occupancy(o), splat(p), splat_boxes(b) {}
};

struct FormatEntry {
  Format id{};                   // the structure file's format code: stable, never reused
  const char* name = "";         // command line, file name <name>.ssv, records
  const char* description = "";  // one line for `ssvdag formats`
  SourceGraph graph = SourceGraph::kPlain;
  FormatOptions options;
  LeafSize default_leaf = LeafSize::k4;  // when options.leaf_size; else the recorded value
  // Built when no structure list is given (`build`, sweep configs): the compared
  // structures. Baselines (psvo) are built on request only.
  bool default_build = true;
  // The layout header (valid C++ and GLSL; the source of truth of the bytes), relative to
  // the source root, and the prefix of its format interface functions (<prefix>_root,
  // _root_tag, _child_mask, _has_child, _child, _leaf), which the GL program binds to the
  // traversal (which tests one child with _has_child; _child_mask lists them all).
  const char* layout_header = "";
  const char* layout_prefix = "";  // empty: not traversable
  // Its pointer transforms are not (only) the 8 reflections: the layout header defines
  // <prefix>_compose(state, tag) and <prefix>_slot(state, a) (raytrace/shaders/traverse.h),
  // and its C++ traits F::compose and F::slot; else the traversal XORs reflections.
  bool transforms = false;
  EncodeFn encode = nullptr;
  ValidateFn validate = nullptr;
  CursorFn open_cursor = nullptr;
  Tracer trace;  // null: storage only, not traversable

  bool traversable() const { return trace.rays != nullptr; }
};

// The graphs of a reduction, for encoders; a UsageError when the reduction did not keep
// the one asked for (reduce_options_for sets them from the entries' `graph`).
const PlainDag& plain_graph(const Reducer::Result& r);
const SymDag& reflective_graph(const Reducer::Result& r);
const PlainDag& tree_graph(const Reducer::Result& r);

// Every registered structure, in registration order (the order of default lists and
// tables).
std::span<const FormatEntry* const> registered_formats();
// Throws FormatError for an id no structure registers.
const FormatEntry& format_entry(Format f);
const FormatEntry* find_format_id(uint32_t id);
const FormatEntry* find_format(std::string_view name);
// The names of the registered structures, comma-separated (for messages and help).
std::string format_names(bool default_build_only = false);
std::vector<Format> default_formats();
std::vector<std::string> default_format_names();
std::string traversable_format_names();  // comma-separated
// The names of the structures an option applies to, '/'-separated (help texts).
std::string format_names_reading(bool FormatOptions::*option);

}  // namespace ssv
