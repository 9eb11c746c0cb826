#pragma once
// Benchmarks against a peer in the same run: each iteration times the subject and then the peer on the same input,
// the benchmark's own time is the subject's (manual time), and two counters print the comparison:
//   peer_ms  — the peer's mean time per iteration, milliseconds
//   x_peer   — subject time / peer time (below 1: the subject is faster)
#include <benchmark/benchmark.h>

#include <chrono>

namespace tmtrack::bench {

template <class Subject, class Peer>
void run_against_peer(benchmark::State& state, Subject&& subject, Peer&& peer) {
  using clock = std::chrono::steady_clock;
  double subject_s = 0.0, peer_s = 0.0;
  for (auto _ : state) {
    const auto t0 = clock::now();
    subject();
    const auto t1 = clock::now();
    peer();
    const auto t2 = clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    subject_s += s;
    peer_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(s);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["peer_ms"] = benchmark::Counter(n > 0 ? peer_s / n * 1e3 : 0.0);
  state.counters["x_peer"] = benchmark::Counter(peer_s > 0 ? subject_s / peer_s : 0.0);
}

}  // namespace tmtrack::bench
