// Fuzz target for the scenario loader and `targetkit check`: any input must end as accepted,
// InputError (exit 2) or NumericalError (exit 1) -- never another exception, a crash or a hang.
//
// LLVMFuzzerTestOneInput is the libFuzzer entry point. Without libFuzzer (the default build,
// g++), main() below is a standalone mutation driver: it mutates the files of a corpus
// directory (scenarios/), runs every input in a worker process with a per-input time limit,
// restarts the worker after a crash or hang, and saves each such input (docs/validation.md,
// "Fuzzing").
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/scenario.hpp"

namespace {

enum class Outcome { Valid, InputError, NumericalError, Internal };

/// What `targetkit check` does with a scenario text.
Outcome check_text(const std::string& text, std::string* message) {
  try {
    (void)targetkit::io::load_scenario(targetkit::io::ScenarioDocument::parse(text, "fuzz.yaml"));
    return Outcome::Valid;
  } catch (const targetkit::InputError&) {
    return Outcome::InputError;
  } catch (const targetkit::NumericalError&) {
    return Outcome::NumericalError;
  } catch (const std::exception& e) {
    if (message) *message = e.what();
    return Outcome::Internal;
  } catch (...) {
    if (message) *message = "unknown exception";
    return Outcome::Internal;
  }
}

}  // namespace

// libFuzzer's entry point: the name is libFuzzer's.
extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming)
    const std::uint8_t* data, std::size_t size) {
  std::string message;
  if (check_text(std::string(reinterpret_cast<const char*>(data), size), &message) ==
      Outcome::Internal) {
    std::fprintf(stderr, "internal error: %s\n", message.c_str());
    std::abort();  // a finding for libFuzzer
  }
  return 0;
}

#ifndef TK_FUZZ_LIBFUZZER

namespace {

// Tokens the fuzz findings of issue 17 were made of, and their neighbours.
const std::array<std::string_view, 40> kValues = {"~",
                                                  "null",
                                                  "",
                                                  "0",
                                                  "-0",
                                                  "-1",
                                                  "1e-320",
                                                  "4.9e-324",
                                                  "1e-300",
                                                  "1e300",
                                                  "1.7e308",
                                                  "1e999",
                                                  "-1e300",
                                                  ".nan",
                                                  ".inf",
                                                  "-.inf",
                                                  "9223372036854775808",
                                                  "2147483648",
                                                  "-2147483649",
                                                  "1e8",
                                                  "100000001",
                                                  "!!str 5",
                                                  "!!int 5",
                                                  "!foo bar",
                                                  "[a, b]",
                                                  "{a: 1}",
                                                  "[]",
                                                  "{}",
                                                  "'\xff'",
                                                  R"("\xff")",
                                                  "\xc3\x28",
                                                  "yes",
                                                  "True",
                                                  "2400-01-01T00:00:00 TDB",
                                                  "1000-01-01T00:00:00 UTC",
                                                  "j2000",
                                                  "EME2000",
                                                  "[1e300, 1e300, 1e300]",
                                                  "[0, 0, 0]",
                                                  "*a"};
const std::array<std::string_view, 12> kLines = {"? [a, b]\n: 1\n",
                                                 "---\nname: second\n",
                                                 "key: ~\n",
                                                 "x: !!str 5\n",
                                                 "# \xff\xfe\n",
                                                 "name: \"\\xff\"\n",
                                                 "a: &a [1, 2]\nb: *a\n",
                                                 "  nested: {a: 1, a: 2}\n",
                                                 "...\n",
                                                 "duration_s: 60\n",
                                                 "max_time_s: 9223372036854775808\n",
                                                 "step_s: 1e-320\n"};

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a < s.size()) {
    const auto b = s.find('\n', a);
    const auto end = b == std::string::npos ? s.size() : b + 1;
    out.push_back(s.substr(a, end - a));
    a = end;
  }
  return out;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l;
  return s;
}

/// Input number `index` of a run: 1 to 4 mutations of one corpus file (deterministic in
/// seed and index, so the supervisor can rebuild the input a worker died on).
std::string make_input(const std::vector<std::string>& corpus, std::uint64_t seed,
                       std::uint64_t index) {
  std::mt19937_64 rng(splitmix(seed ^ splitmix(index)));
  auto pick = [&](std::size_t n) {
    return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1));
  };
  std::string s = corpus[pick(corpus.size())];
  const int n_mut = 1 + static_cast<int>(pick(4));
  for (int m = 0; m < n_mut; ++m) {
    auto lines = split_lines(s);
    switch (pick(10)) {
      case 0: {  // replace a value after "key:" by an interesting token
        if (lines.empty()) break;
        auto& l = lines[pick(lines.size())];
        const auto colon = l.find(": ");
        const std::string tok(kValues[pick(kValues.size())]);
        if (colon != std::string::npos) {
          l.resize(colon + 2);
          l += tok;
          l += '\n';
        }
        break;
      }
      case 1: {  // scale a number
        if (lines.empty()) break;
        auto& l = lines[pick(lines.size())];
        const auto colon = l.find(": ");
        if (colon == std::string::npos) break;
        const char* start = l.c_str() + colon + 2;
        char* end = nullptr;
        const double v = std::strtod(start, &end);
        if (end == start) break;
        const double factors[] = {1e-300, 1e-12, 1e-3, -1.0, 0.0, 1e3, 1e12, 1e300};
        l = l.substr(0, colon + 2) + fmt::format("{:.17g}", v * factors[pick(8)]) + "\n";
        break;
      }
      case 2:  // insert an interesting line
        lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)),
                     std::string(kLines[pick(kLines.size())]));
        break;
      case 3:  // duplicate a line (duplicate keys)
        if (!lines.empty()) {
          const auto i = pick(lines.size());
          lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
        }
        break;
      case 4:  // delete a line
        if (!lines.empty()) lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
        break;
      case 5: {  // splice a line of another corpus file
        const auto other = split_lines(corpus[pick(corpus.size())]);
        if (!other.empty()) {
          lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)),
                       other[pick(other.size())]);
        }
        break;
      }
      case 6: {  // change a line's indentation
        if (lines.empty()) break;
        auto& l = lines[pick(lines.size())];
        if (pick(2) == 0 && l.size() >= 2 && l[0] == ' ')
          l.erase(0, 2);
        else
          l.insert(0, "  ");
        break;
      }
      case 7: {  // flip a byte
        if (s.empty()) break;
        // The bit first, then the byte: the order of the compound assignment's operands.
        const unsigned bit = 1u << pick(8);
        char& c = s[pick(s.size())];
        c = static_cast<char>(static_cast<unsigned char>(c) ^ bit);
        continue;
      }
      case 8: {  // insert a random byte or a YAML indicator
        const std::string_view ind = "[]{}:,-?&*!|>'\"%@`#\t\n ";
        const char c = pick(2) ? ind[pick(ind.size())] : static_cast<char>(pick(256));
        s.insert(s.begin() + static_cast<long>(pick(s.size() + 1)), c);
        continue;
      }
      default: {  // delete a byte range
        if (s.empty()) break;
        const auto a = pick(s.size());
        s.erase(a, 1 + pick(std::min<std::size_t>(16, s.size() - a)));
        continue;
      }
    }
    s = join_lines(lines);
  }
  return s;
}

/// Shared between the supervisor and its worker process.
struct Shared {
  std::atomic<std::uint64_t> next;  // index the worker is on (or will take next)
  std::atomic<std::uint64_t> counts[4];
  std::atomic<std::uint64_t> slowest_index;
  std::atomic<std::int64_t> slowest_us;
};

struct Options {
  std::string corpus_dir = "scenarios";
  std::string artifacts = "fuzz-artifacts";
  std::uint64_t runs = 10000;
  std::uint64_t seed = 1;
  unsigned timeout_s = 10;
};

void save(const Options& o, const std::string& what, std::uint64_t index, const std::string& text,
          const std::string& note) {
  std::filesystem::create_directories(o.artifacts);
  const auto path = fmt::format("{}/{}-seed{}-{}.yaml", o.artifacts, what, o.seed, index);
  std::ofstream(path, std::ios::binary) << text;
  std::fprintf(stderr, "%s: input %llu saved as %s%s%s\n", what.c_str(),
               static_cast<unsigned long long>(index), path.c_str(), note.empty() ? "" : ": ",
               note.c_str());
}

[[noreturn]] void worker(const Options& o, const std::vector<std::string>& corpus, Shared* sh) {
  // The per-input limit: SIGALRM's default action ends the worker, which the supervisor sees.
  for (std::uint64_t i = sh->next.load(); i < o.runs; i = sh->next.load()) {
    const std::string text = make_input(corpus, o.seed, i);
    ::alarm(o.timeout_s);
    const auto t0 = std::chrono::steady_clock::now();
    std::string message;
    const Outcome r = check_text(text, &message);
    const auto us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    ::alarm(0);
    sh->counts[static_cast<int>(r)].fetch_add(1);
    if (us > sh->slowest_us.load()) {
      sh->slowest_us.store(us);
      sh->slowest_index.store(i);
    }
    if (r == Outcome::Internal) save(o, "internal", i, text, message);
    sh->next.store(i + 1);
  }
  std::fflush(stderr);
  ::_exit(0);
}

int usage() {
  std::fprintf(stderr,
               "usage: fuzz_scenario [--corpus DIR] [--runs N] [--seed S] [--timeout-s T] "
               "[--artifacts DIR]\n"
               "Mutates the .yaml files of DIR (default scenarios) N times (default 10000) and "
               "runs each input\nthrough the scenario loader as `targetkit check` does. Exit 0 "
               "when no input ended as an\ninternal error, a crash or a hang (more than T s, "
               "default 10); such inputs are saved in\nthe artifacts directory (default "
               "fuzz-artifacts).\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage();
    const std::string v = argv[++i];
    try {
      if (a == "--corpus")
        o.corpus_dir = v;
      else if (a == "--artifacts")
        o.artifacts = v;
      else if (a == "--runs")
        o.runs = std::stoull(v);
      else if (a == "--seed")
        o.seed = std::stoull(v);
      else if (a == "--timeout-s")
        o.timeout_s = static_cast<unsigned>(std::stoul(v));
      else
        return usage();
    } catch (const std::exception&) {
      return usage();
    }
  }
  std::vector<std::string> corpus;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(o.corpus_dir, ec)) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    corpus.push_back(ss.str());
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "fuzz_scenario: no .yaml files in '%s'\n", o.corpus_dir.c_str());
    return 2;
  }
  std::sort(corpus.begin(), corpus.end());  // the same inputs whatever the directory order

  auto* sh = static_cast<Shared*>(
      ::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  if (sh == MAP_FAILED) return 3;
  new (sh) Shared{};
  std::uint64_t crashes = 0, hangs = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (sh->next.load() < o.runs) {
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) return 3;
    if (pid == 0) worker(o, corpus, sh);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) break;
    const std::uint64_t i = sh->next.load();
    const bool hang = WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM;
    (hang ? hangs : crashes) += 1;
    save(o, hang ? "hang" : "crash", i, make_input(corpus, o.seed, i),
         WIFSIGNALED(status) ? fmt::format("signal {}", WTERMSIG(status))
                             : fmt::format("exit status {}", WEXITSTATUS(status)));
    sh->next.fetch_add(1);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto n = [&](Outcome r) {
    return static_cast<unsigned long long>(sh->counts[static_cast<int>(r)].load());
  };
  std::printf(
      "fuzz_scenario: %llu inputs (seed %llu) in %.1f s: %llu valid, %llu input errors, %llu "
      "numerical errors, %llu internal errors, %llu crashes, %llu hangs (> %u s); slowest input "
      "%llu took %.3f s\n",
      static_cast<unsigned long long>(o.runs), static_cast<unsigned long long>(o.seed), wall,
      n(Outcome::Valid), n(Outcome::InputError), n(Outcome::NumericalError), n(Outcome::Internal),
      static_cast<unsigned long long>(crashes), static_cast<unsigned long long>(hangs), o.timeout_s,
      static_cast<unsigned long long>(sh->slowest_index.load()), sh->slowest_us.load() * 1e-6);
  return n(Outcome::Internal) + crashes + hangs == 0 ? 0 : 1;
}

#endif  // TK_FUZZ_LIBFUZZER
