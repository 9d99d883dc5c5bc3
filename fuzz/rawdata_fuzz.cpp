// libFuzzer target: the pose-stream reader (ingest/rawdata.h). The reader takes a path,
// so the input goes into a memfd. Small windows and batches make the window-carry and
// batch-boundary code run on small inputs too.
#include <cstdint>

#include "base/error.h"
#include "fuzz/fuzz_support.h"
#include "ingest/rawdata.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  // First byte picks the window size (64 B .. 16 KiB), the rest is the file.
  size_t window = size_t{64} << (data[0] % 9);
  placekb::fuzz::MemFile file(data + 1, size - 1);
  std::vector<placekb::ingest::Entity> declared(2);
  declared[0].name = "Cup_1";
  declared[0].cls = "Cup";
  declared[1].name = "BPMannequin_2";
  declared[1].cls = "BPMannequin";
  declared[1].kind = "human";
  placekb::ingest::RawDataOptions opts;
  opts.window = window;
  opts.batch = window;
  opts.batch_samples = 7;
  try {
    placekb::ingest::RawDataReader reader(file.path(), declared, opts);
    uint64_t seen = 0;
    size_t announced = declared.size();
    reader.run([&](placekb::ingest::PoseBatch& b) {
      if (!b.new_entities.empty()) {
        if (b.first_new != announced) __builtin_trap();  // new actors are numbered densely
        announced += b.new_entities.size();
      }
      for (const auto& it : b.samples) {
        if (it.entity >= announced) __builtin_trap();  // an actor never announced
        ++seen;
      }
      return true;
    });
    if (seen != reader.samples()) __builtin_trap();
  } catch (const placekb::Error&) {
  }
  return 0;
}
