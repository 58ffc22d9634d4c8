#include "ahrs/app/calibration.hpp"

#include "le.hpp"

namespace ahrs::app {

using core::finite;

void record_encode(const CalibrationRecord& c, uint8_t out[kRecordBytes]) {
  uint8_t* p = out;
  for (float g : c.genes.s) { le::put_f32(p, g); p += 4; }
  for (float v : c.norm.centre) { le::put_f32(p, v); p += 4; }
  le::put_f32(p, c.norm.scale); p += 4;
  le::put_f32(p, c.fitness_rms); p += 4;
  le::put_u32(p, c.generations); p += 4;
  le::put_u64(p, c.seed); p += 8;
  le::put_u32(p, c.dataset_id); p += 4;
  le::put_u32(p, c.dataset_crc); p += 4;
  le::put_u32(p, c.sample_count); p += 4;
  *p++ = static_cast<uint8_t>(c.source);
  *p++ = static_cast<uint8_t>(c.method);
  le::put_u16(p, c.gene_mask);
}

bool record_decode(const uint8_t in[kRecordBytes], CalibrationRecord& out) {
  CalibrationRecord c{};
  const uint8_t* p = in;
  for (float& g : c.genes.s) { g = le::get_f32(p); p += 4; }
  for (float& v : c.norm.centre) { v = le::get_f32(p); p += 4; }
  c.norm.scale = le::get_f32(p); p += 4;
  c.fitness_rms = le::get_f32(p); p += 4;
  c.generations = le::get_u32(p); p += 4;
  c.seed = le::get_u64(p); p += 8;
  c.dataset_id = le::get_u32(p); p += 4;
  c.dataset_crc = le::get_u32(p); p += 4;
  c.sample_count = le::get_u32(p); p += 4;
  const uint8_t src = *p++;
  const uint8_t method = *p++;
  c.gene_mask = le::get_u16(p);
  if ((c.gene_mask & ~0x01ffu) != 0) return false;
  for (float g : c.genes.s)
    if (!finite(g)) return false;
  for (float v : c.norm.centre)
    if (!finite(v)) return false;
  if (!finite(c.fitness_rms) || !finite(c.norm.scale) || !(c.norm.scale > 0.0f)) return false;
  c.source = static_cast<CalSource>(src);
  c.method = static_cast<FitMethod>(method);
  if (c.source == CalSource::none || !ahrs::protocol::is_valid(c.source) ||
      !ahrs::protocol::is_valid(c.method))
    return false;
  out = c;
  return true;
}

}  // namespace ahrs::app
