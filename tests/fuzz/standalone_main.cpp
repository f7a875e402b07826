// A seeded random driver for fuzz targets, for toolchains without libFuzzer: it feeds
// LLVMFuzzerTestOneInput random byte strings from a fixed-seed generator (so a failure
// reproduces exactly), for a number of inputs or a time budget, or replays files given as
// arguments. Usage: fuzz_standalone [-runs=N] [-seed=S] [-max_total_time=SECONDS] [FILE...]
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {
const std::uint8_t* g_input = nullptr;
std::size_t g_size = 0;

// On abort (a violated contract, or a sanitizer report with abort_on_error=1) the input that
// caused it is written to ./crash-standalone, to be replayed with `fuzz_standalone FILE`.
extern "C" void save_input(int sig) {
  const int fd = ::open("crash-standalone", O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    if (g_input && g_size) (void)!::write(fd, g_input, g_size);
    ::close(fd);
  }
  const char msg[] = "fuzz_standalone: input written to crash-standalone\n";
  (void)!::write(2, msg, sizeof msg - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
}  // namespace

int main(int argc, char** argv) {
  long long runs = -1;
  unsigned long long seed = 1;
  double max_seconds = 60;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-runs=", 0) == 0)
      runs = std::atoll(a.c_str() + 6);
    else if (a.rfind("-seed=", 0) == 0)
      seed = std::strtoull(a.c_str() + 6, nullptr, 10);
    else if (a.rfind("-max_total_time=", 0) == 0)
      max_seconds = std::atof(a.c_str() + 16);
    else
      files.push_back(a);
  }
  if (!files.empty()) {
    for (const std::string& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      std::printf("replayed %s (%zu bytes)\n", f.c_str(), bytes.size());
    }
    return 0;
  }
  std::signal(SIGABRT, save_input);
  std::mt19937_64 gen(seed);
  std::vector<std::uint8_t> buffer;
  const auto start = std::chrono::steady_clock::now();
  long long done = 0;
  for (; runs < 0 || done < runs; ++done) {
    if ((done & 1023) == 0) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (elapsed >= max_seconds) break;
    }
    // Lengths from empty to 2 KiB, biased to short inputs; bytes biased to a few values so that
    // tags and special numbers come up often.
    const std::size_t size = std::size_t(gen() % 2048) >> (gen() % 4);
    buffer.resize(size);
    for (std::size_t i = 0; i < size; ++i) {
      const std::uint64_t r = gen();
      buffer[i] = (r & 3) == 0 ? std::uint8_t((r >> 8) % 4) : std::uint8_t(r >> 16);
    }
    g_input = buffer.data();
    g_size = buffer.size();
    LLVMFuzzerTestOneInput(buffer.data(), buffer.size());
  }
  std::printf("fuzz_standalone: %lld inputs, seed %llu, no contract violated\n", done, seed);
  return 0;
}
