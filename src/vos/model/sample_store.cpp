#include "vos/model/sample_store.h"

#include <glm/gtc/packing.hpp>

namespace vos {

std::uint64_t SampleStore::byte_size() const {
  return vertex_offset.size() * sizeof(std::uint64_t) + ray_count.size() * sizeof(std::uint16_t) +
         ray_length.size() * sizeof(std::uint16_t) + intensity.size() * sizeof(std::uint16_t) +
         position.size() * sizeof(std::uint8_t) + steps.size() + shade.size() + shade_mid.size() + intensity8.size();
}

float float_from_half(std::uint16_t h) { return glm::unpackHalf1x16(h); }

float SampleStore::length(std::uint64_t ray) const { return float_from_half(ray_length[ray]); }

}  // namespace vos
