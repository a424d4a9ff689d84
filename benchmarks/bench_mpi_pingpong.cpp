// bench_mpi_pingpong: the MPI latency and bandwidth this machine gives the solver, as inputs of the
// strong-scaling model (benchmarks/scaling_model/scaling_model.py).
//
//   mpiexec -np 2 bench_mpi_pingpong [--min-bytes 8] [--max-bytes 8388608] [--csv pingpong.csv]
//
// 1. Ping-pong between ranks 0 and 1 (blocking MPI_Send / MPI_Recv of MPI_BYTE), message sizes from
//    --min-bytes to --max-bytes in factors of 2; one-way time = round trip / 2, the median of
//    --samples timed batches (each batch long enough to be well above the clock's resolution), and
//    their minimum ("best": what the hardware gives when nothing else is scheduled).
//    The bandwidth is bytes / one-way time; the latency is the one-way time of the smallest message.
//    A least-squares fit t(m) = alpha + m / beta over the messages of at least --fit-min-bytes
//    gives the bandwidth of the model's halo term (the small messages give its latency).
// 2. MPI_Allreduce of 1 double (sum) over all ranks: the reduction latency of a CG iteration,
//    median of batches; also 8 doubles and an MPI_Barrier.
// Ranks other than 0 and 1 take part only in the collectives.
//
// On one machine the messages go through shared memory (Open MPI's vader BTL): these are not the
// figures of a cluster interconnect, and the model states the cluster's separately.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <mpi.h>
#include <CLI/CLI.hpp>

namespace {

/// Median and minimum of timed batches: the median is what a run on this (shared) machine sees,
/// the minimum what the hardware gives when nothing else is scheduled.
struct Sample {
  double median = 0, best = 0;
};
Sample summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.front()};
}

/// Repetitions per batch so that one batch takes about `target` seconds, from a trial time `t1`.
int repetitions_for(double t1, double target) {
  if (t1 <= 0) return 1000;
  return static_cast<int>(std::clamp(target / t1, 1.0, 1e6));
}

/// One-way time of a message of `bytes` between ranks 0 and 1 (other ranks return 0).
Sample pingpong(std::vector<char>& buf, std::size_t bytes, int samples, double batch_seconds, int rank) {
  MPI_Comm comm = MPI_COMM_WORLD;
  const int n = static_cast<int>(bytes);
  auto round_trips = [&](int reps) {
    for (int r = 0; r < reps; ++r) {
      if (rank == 0) {
        MPI_Send(buf.data(), n, MPI_BYTE, 1, 7, comm);
        MPI_Recv(buf.data(), n, MPI_BYTE, 1, 7, comm, MPI_STATUS_IGNORE);
      } else if (rank == 1) {
        MPI_Recv(buf.data(), n, MPI_BYTE, 0, 7, comm, MPI_STATUS_IGNORE);
        MPI_Send(buf.data(), n, MPI_BYTE, 0, 7, comm);
      }
    }
  };
  // Warm-up (connection set-up, page faults of the buffers), then a trial to size the batches;
  // rank 0 decides and tells rank 1 so both run the same number of round trips.
  round_trips(5);
  int reps = 0;
  if (rank == 0) {
    const double t0 = MPI_Wtime();
    round_trips(10);
    reps = repetitions_for((MPI_Wtime() - t0) / 10, batch_seconds);
    MPI_Send(&reps, 1, MPI_INT, 1, 8, comm);
  } else if (rank == 1) {
    round_trips(10);
    MPI_Recv(&reps, 1, MPI_INT, 0, 8, comm, MPI_STATUS_IGNORE);
  }
  std::vector<double> one_way;
  for (int s = 0; s < samples; ++s) {
    const double t0 = MPI_Wtime();
    round_trips(reps);
    one_way.push_back((MPI_Wtime() - t0) / (2.0 * reps));
  }
  return rank <= 1 ? summarise(one_way) : Sample{};
}

/// Time of one call of `op` over all ranks (batches sized on rank 0, broadcast).
template <class Op>
Sample collective(Op op, int samples, double batch_seconds) {
  MPI_Comm comm = MPI_COMM_WORLD;
  for (int r = 0; r < 20; ++r) op();
  MPI_Barrier(comm);
  double t0 = MPI_Wtime();
  for (int r = 0; r < 50; ++r) op();
  double trial = (MPI_Wtime() - t0) / 50;
  MPI_Bcast(&trial, 1, MPI_DOUBLE, 0, comm);
  const int reps = repetitions_for(trial, batch_seconds);
  std::vector<double> per_call;
  for (int s = 0; s < samples; ++s) {
    MPI_Barrier(comm);
    t0 = MPI_Wtime();
    for (int r = 0; r < reps; ++r) op();
    double t = (MPI_Wtime() - t0) / reps;
    MPI_Allreduce(MPI_IN_PLACE, &t, 1, MPI_DOUBLE, MPI_MAX, comm);
    per_call.push_back(t);
  }
  return summarise(per_call);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"MPI ping-pong latency and bandwidth, and allreduce latency (inputs of the scaling model)"};
  long long min_bytes = 8, max_bytes = 8LL << 20, fit_min_bytes = 64LL << 10;
  int samples = 7;
  double batch_seconds = 0.05;
  std::string csv;
  app.add_option("--min-bytes", min_bytes, "smallest message")->check(CLI::Range(1LL, 1LL << 30));
  app.add_option("--max-bytes", max_bytes, "largest message")->check(CLI::Range(1LL, 1LL << 30));
  app.add_option("--fit-min-bytes", fit_min_bytes, "smallest message in the bandwidth fit")
      ->check(CLI::Range(1LL, 1LL << 30));
  app.add_option("--samples", samples, "timed batches per size (the median is reported)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--batch-seconds", batch_seconds, "about this long per batch")->check(CLI::PositiveNumber);
  app.add_option("--csv", csv, "also write the ping-pong table and the collectives to this CSV file");
  CLI11_PARSE(app, argc, argv);
  if (min_bytes > max_bytes) {
    std::fprintf(stderr, "bench_mpi_pingpong: error: --min-bytes %lld exceeds --max-bytes %lld\n", min_bytes,
                 max_bytes);
    return 1;
  }

  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size < 2) {
    if (rank == 0)
      std::fprintf(stderr, "bench_mpi_pingpong: error: needs at least 2 ranks (mpiexec -np 2)\n");
    MPI_Finalize();
    return 1;
  }
  char host[MPI_MAX_PROCESSOR_NAME] = {};
  int host_len = 0;
  MPI_Get_processor_name(host, &host_len);

  std::vector<char> buf(static_cast<std::size_t>(max_bytes), 1);
  struct Row {
    long long bytes;
    Sample t;
  };
  std::vector<Row> rows;
  for (long long m = min_bytes; m <= max_bytes; m *= 2)
    rows.push_back({m, pingpong(buf, static_cast<std::size_t>(m), samples, batch_seconds, rank)});

  double one = 1, eight[8] = {}, out8[8] = {};
  const Sample allreduce_1 = collective(
      [&] {
        double r = 0;
        MPI_Allreduce(&one, &r, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
      },
      samples, batch_seconds);
  const Sample allreduce_8 = collective(
      [&] { MPI_Allreduce(eight, out8, 8, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD); }, samples, batch_seconds);
  const Sample barrier = collective([&] { MPI_Barrier(MPI_COMM_WORLD); }, samples, batch_seconds);

  if (rank == 0) {
    // t = alpha + m / beta by least squares over the large messages.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int nfit = 0;
    for (const auto& r : rows)
      if (r.bytes >= fit_min_bytes) {
        const double x = static_cast<double>(r.bytes), y = r.t.median;
        sx += x, sy += y, sxx += x * x, sxy += x * y, ++nfit;
      }
    double fit_alpha = 0, fit_beta = 0;
    if (nfit >= 2) {
      const double slope = (nfit * sxy - sx * sy) / (nfit * sxx - sx * sx);
      fit_alpha = (sy - slope * sx) / nfit;
      fit_beta = slope > 0 ? 1 / slope : 0;
    }
    fmt::print(
        "bench_mpi_pingpong: {} ranks, ranks 0 and 1 on {}; one-way time = round trip / 2, median of {} "
        "batches of ~{:.0f} ms\n",
        size, std::string(host, host_len), samples, 1e3 * batch_seconds);
    fmt::print("  {:>10} {:>12} {:>10} {:>12} {:>10}\n", "bytes", "one-way us", "GB/s", "best us",
               "best GB/s");
    for (const auto& r : rows)
      fmt::print("  {:>10} {:>12.3f} {:>10.3f} {:>12.3f} {:>10.3f}\n", r.bytes, 1e6 * r.t.median,
                 r.bytes / r.t.median / 1e9, 1e6 * r.t.best, r.bytes / r.t.best / 1e9);
    fmt::print("  latency (one-way, {} B)          {:8.3f} us (best {:.3f} us)\n", rows.front().bytes,
               1e6 * rows.front().t.median, 1e6 * rows.front().t.best);
    if (fit_beta > 0)
      fmt::print("  fit t = alpha + m/beta, m >= {} B: alpha {:.3f} us, beta {:.3f} GB/s\n", fit_min_bytes,
                 1e6 * fit_alpha, fit_beta / 1e9);
    fmt::print("  MPI_Allreduce, 1 double          {:8.3f} us (best {:.3f} us; {} ranks)\n",
               1e6 * allreduce_1.median, 1e6 * allreduce_1.best, size);
    fmt::print("  MPI_Allreduce, 8 doubles         {:8.3f} us (best {:.3f} us)\n", 1e6 * allreduce_8.median,
               1e6 * allreduce_8.best);
    fmt::print("  MPI_Barrier                      {:8.3f} us (best {:.3f} us)\n", 1e6 * barrier.median,
               1e6 * barrier.best);
    if (!csv.empty()) {
      std::ofstream out(csv);
      if (!out) {
        std::fprintf(stderr, "bench_mpi_pingpong: error: cannot write %s\n", csv.c_str());
        MPI_Abort(MPI_COMM_WORLD, 1);
      }
      out << "kind,bytes,seconds,best_seconds\n";
      for (const auto& r : rows)
        out << fmt::format("pingpong,{},{:.6e},{:.6e}\n", r.bytes, r.t.median, r.t.best);
      out << fmt::format("allreduce,8,{:.6e},{:.6e}\n", allreduce_1.median, allreduce_1.best);
      out << fmt::format("allreduce,64,{:.6e},{:.6e}\n", allreduce_8.median, allreduce_8.best);
      out << fmt::format("barrier,0,{:.6e},{:.6e}\n", barrier.median, barrier.best);
      if (fit_beta > 0) {
        out << fmt::format("fit_alpha,{},{:.6e},\n", fit_min_bytes, fit_alpha);
        out << fmt::format("fit_inverse_beta,{},{:.6e},\n", fit_min_bytes, 1 / fit_beta);
      }
      if (!out) {
        std::fprintf(stderr, "bench_mpi_pingpong: error: writing %s failed\n", csv.c_str());
        MPI_Abort(MPI_COMM_WORLD, 1);
      }
    }
  }
  MPI_Finalize();
  return 0;
}
