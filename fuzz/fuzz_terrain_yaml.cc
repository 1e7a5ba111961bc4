// libFuzzer target: a terrain file (terrains/*.yaml) or a terrain family (terrains/families/*.yaml)
// as a user hands it to --terrain or --family. The first byte picks which reader; the rest is
// the file's text. An accepted terrain is also queried as the planners and the simulator use it
// (heights, normals, costs, its MJCF); an accepted family is instantiated at two seeds.
// Seeds: terrains/, terrains/families/, tests/data/terrains/, tests/data/bad_terrains/.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "quadstep/terrain/terrain_family.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

// A few queries over the terrain's plan-view box, as the planners and the scene make them.
void query(const quadstep::terrain::TerrainSpec& t) {
  const auto& b = t.bounds();
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; j <= 4; ++j) {
      const double x = b.min_x + (b.max_x - b.min_x) * i / 4.0;
      const double y = b.min_y + (b.max_y - b.min_y) * j / 4.0;
      (void)t.height(x, y);
      (void)t.normal(x, y);
      (void)t.cost(x, y);
      (void)t.friction(x, y);
    }
  (void)t.max_height(b.min_x, b.min_y, b.max_x, b.max_y);
  (void)t.mjcf_assets();
  (void)t.mjcf_worldbody();
  (void)t.mjcf_hfield_data();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool family = data[0] & 1;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  quadstep::fuzz::expect_input_errors_only([&] {
    if (family) {
      const auto f = quadstep::terrain::TerrainFamily::parse(text, "fuzz-family.yaml");
      for (std::uint64_t seed : {1u, 2u}) query(f.instantiate(seed).spec);
    } else {
      query(quadstep::terrain::TerrainSpec::parse(text, "fuzz-terrain.yaml"));
    }
  });
  return 0;
}
