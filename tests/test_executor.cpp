#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "furrow/error.hpp"
#include "furrow/graph/buffer_pool.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/opencl/cl_error.hpp"
#include "furrow/opencl/runtime.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;
using furrow::DeviceError;
using furrow::InputError;

namespace {

opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
}

// One tile's chain on the device: upload a, out = a * 2 + b + 0, download. Returns the tasks.
struct TileChain {
  graph::Task upload, kernel, download;
};

TileChain scale_tile(graph::TaskGraph& g, const std::string& name, const std::vector<float>& in,
                     std::vector<float>& out, std::size_t offset, std::size_t n) {
  auto group = g.group(name, 2 * n * sizeof(float));
  auto buffers = std::make_shared<std::vector<cl::Buffer>>();
  auto up = g.device(name + " upload", group, [=, &in](graph::DeviceCall& c) {
    buffers->push_back(c.buffer(n * sizeof(float)));
    buffers->push_back(c.buffer(n * sizeof(float)));
    cl::Event e;
    c.queue().enqueueWriteBuffer((*buffers)[0], CL_FALSE, 0, n * sizeof(float), in.data() + offset,
                                 c.wait_list(), &e);
    c.moved(n * sizeof(float));
    return e;
  });
  auto k = g.device(name + " kernel", group, [=](graph::DeviceCall& c) {
    cl::Kernel kernel = c.runtime().kernel("smoke.cl", "scale_add");
    kernel.setArg(0, (*buffers)[0]);
    kernel.setArg(1, (*buffers)[0]);
    kernel.setArg(2, (*buffers)[1]);
    kernel.setArg(3, 2.0f);
    cl::Event e;
    c.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n), cl::NullRange,
                                   c.wait_list(), &e);
    return e;
  });
  auto down = g.device(name + " download", group, [=, &out](graph::DeviceCall& c) {
    cl::Event e;
    c.queue().enqueueReadBuffer((*buffers)[1], CL_FALSE, 0, n * sizeof(float), out.data() + offset,
                                c.wait_list(), &e);
    c.moved(n * sizeof(float));
    return e;
  });
  up.precede(k);
  k.precede(down);
  return {up, k, down};
}

}  // namespace

TEST_CASE("a diamond runs in dependency order") {
  graph::TaskGraph g;
  std::mutex m;
  std::vector<std::string> order;
  auto log = [&](const char* name) {
    return [&, name] {
      std::lock_guard<std::mutex> lock(m);
      order.push_back(name);
    };
  };
  auto a = g.host("a", log("a"));
  auto b = g.host("b", log("b"));
  auto c = g.host("c", log("c"));
  auto d = g.host("d", log("d"));
  a.precede(b).precede(c);
  d.succeed(b).succeed(c);
  graph::Executor ex({&runtime()}, {0, 2});
  const auto stats = ex.run(g);
  stats.wait();
  REQUIRE(order.size() == 4);
  CHECK(order.front() == "a");
  CHECK(order.back() == "d");
  CHECK(stats.tasks_done == 4);
}

TEST_CASE(
    "device chains over tiles give the right values with independent tiles in flight together") {
  const std::size_t tiles = 8, n = 4096;
  std::vector<float> in(tiles * n), out(tiles * n, -1.0f);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = float(i % 1000);
  graph::TaskGraph g;
  for (std::size_t t = 0; t < tiles; ++t)
    scale_tile(g, "tile " + std::to_string(t), in, out, t * n, n);
  graph::Executor ex({&runtime()});
  const auto stats = ex.run(g);
  stats.wait();
  for (std::size_t i = 0; i < in.size(); ++i) REQUIRE(out[i] == 3.0f * in[i]);
  // The executor's own counters: several tiles admitted, several commands enqueued at once
  // (a chain is enqueued whole, its edges as event wait lists).
  CHECK(stats.max_groups_in_flight > 1);
  CHECK(stats.max_device_tasks_in_flight >= 3);
  CHECK(stats.tasks_done == 3 * tiles);
  CHECK(stats.bytes_moved == 2 * tiles * n * sizeof(float));
}

TEST_CASE("host workers live as long as the executor: every run uses the same threads" *
          doctest::test_suite("host tasks")) {
  graph::Executor ex({&runtime()}, {0, 2});
  std::mutex m;
  std::vector<std::thread::id> seen;
  for (int run = 0; run < 6; ++run) {
    graph::TaskGraph g;
    for (int t = 0; t < 4; ++t)
      g.host("t" + std::to_string(t), [&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        std::lock_guard<std::mutex> lock(m);
        if (std::find(seen.begin(), seen.end(), std::this_thread::get_id()) == seen.end())
          seen.push_back(std::this_thread::get_id());
      });
    ex.run(g).wait();
  }
  CHECK(seen.size() >= 1);
  CHECK(seen.size() <= 2);  // the executor's two workers, not two new ones per run
  CHECK(std::find(seen.begin(), seen.end(), std::this_thread::get_id()) == seen.end());
}

TEST_CASE("two host tasks made ready together run together on two workers" *
          doctest::test_suite("host tasks")) {
  // Each of B and C waits (up to 2 s) for the other to start: they finish at once only if both
  // run. A worker notified for B but not yet awake must not count as free for C too (a take's
  // next frame waited so for this frame's writing).
  graph::Executor ex({&runtime()}, {0, 2});
  int together = 0;
  for (int round = 0; round < 20; ++round) {
    std::mutex m;
    std::condition_variable cv;
    int started = 0;
    bool both = true;
    const auto meet = [&] {
      std::unique_lock<std::mutex> lock(m);
      ++started;
      cv.notify_all();
      if (!cv.wait_for(lock, std::chrono::seconds(2), [&] { return started == 2; })) both = false;
    };
    graph::TaskGraph g;
    auto a = g.host("a", [] {});
    auto b = g.host("b", meet), c = g.host("c", meet);
    a.precede(b);
    a.precede(c);
    ex.run(g).wait();
    together += both;
  }
  CHECK(together == 20);
}

TEST_CASE("host tasks that run graphs with host tasks of their own finish, even on one worker" *
          doctest::test_suite("host tasks")) {
  graph::Executor ex({&runtime()}, {0, 1});
  std::atomic<int> inner_done{0};
  graph::TaskGraph outer;
  std::vector<graph::Task> tasks;
  for (int b = 0; b < 3; ++b)
    tasks.push_back(outer.host("band " + std::to_string(b), [&] {
      // What extract_files' band tasks do: run ops (graphs) from inside a host task.
      graph::TaskGraph inner;
      auto x = inner.host("decode", [&] { ++inner_done; });
      auto y = inner.host("encode", [&] { ++inner_done; });
      x.precede(y);
      ex.run(inner).wait();
    }));
  const auto stats = ex.run(outer);
  stats.wait();
  CHECK(stats.tasks_done == 3);
  CHECK(inner_done == 6);
  CHECK(ex.totals().tasks_done == 9);
}

TEST_CASE("a span inside a host task is on its worker's track and is not counted twice" *
          doctest::test_suite("host tasks")) {
  graph::Executor ex({&runtime()}, {0, 1, true});
  graph::TaskGraph g;
  g.host("band 0", [&] {
    graph::in_span(ex, "to logs", graph::HostSpan::Kind::work,
                   [] { std::this_thread::sleep_for(std::chrono::milliseconds(30)); });
  });
  ex.run(g).wait();
  const auto& t = ex.totals();
  REQUIRE(t.trace.size() == 2);
  CHECK(t.trace[0].track == t.trace[1].track);
  CHECK(t.trace[0].track.rfind("host worker ", 0) == 0);
  const auto& task = t.trace[0].name == "band 0" ? t.trace[0] : t.trace[1];
  const double task_ms = (task.end_us - task.start_us) / 1e3;
  CHECK(task_ms >= 30.0);
  CHECK(t.host_busy_ms == doctest::Approx(task_ms).epsilon(0.01));  // not the task's and the span's
}

TEST_CASE("the memory budget holds while data 16 times the budget goes through") {
  const std::size_t n = 1 << 14, tiles = 32;               // each tile needs 2 n floats = 128 KiB
  const std::size_t budget = 2 * (2 * n * sizeof(float));  // two tiles at a time
  std::vector<float> in(tiles * n), out(tiles * n);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = float(i % 77);
  graph::TaskGraph g;
  for (std::size_t t = 0; t < tiles; ++t)
    scale_tile(g, "tile " + std::to_string(t), in, out, t * n, n);
  graph::Executor ex({&runtime()}, {budget});
  const auto stats = ex.run(g);
  stats.wait();
  CHECK(in.size() * sizeof(float) * 2 >= 16 * budget);
  CHECK(stats.peak_device_bytes.at(0) <= budget);
  CHECK(stats.max_groups_in_flight == 2);
  for (std::size_t i = 0; i < in.size(); ++i) REQUIRE(out[i] == 3.0f * in[i]);
}

TEST_CASE("a tile larger than the budget fails clearly instead of stalling") {
  std::vector<float> in(1024), out(1024);
  graph::TaskGraph g;
  scale_tile(g, "big tile", in, out, 0, 1024);
  graph::Executor ex({&runtime()}, {1024});
  const auto stats = ex.run(g);
  CHECK(stats.tasks_failed == 1);
  CHECK(stats.tasks_cancelled == 2);
  CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("budget"), DeviceError);
}

TEST_CASE("an error stops its dependents and not the rest" * doctest::test_suite("host tasks")) {
  graph::TaskGraph g;
  std::atomic<int> ran{0};
  auto bad = g.host("read frame 2", [] { throw InputError("frame2.exr is truncated"); });
  auto after_bad = g.host("write frame 2", [&] { ++ran; });
  auto after_after = g.host("report frame 2", [&] { ++ran; });
  auto good = g.host("read frame 1", [&] { ++ran; });
  auto after_good = g.host("write frame 1", [&] { ++ran; });
  bad.precede(after_bad);
  after_bad.precede(after_after);
  good.precede(after_good);
  graph::Executor ex({&runtime()});
  const auto stats = ex.run(g);
  CHECK(ran == 2);
  CHECK(stats.tasks_done == 2);
  CHECK(stats.tasks_failed == 1);
  CHECK(stats.tasks_cancelled == 2);
  CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("read frame 2"), InputError);
  CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("frame2.exr is truncated"), InputError);
}

TEST_CASE("a failing device command cancels what depends on it") {
  graph::TaskGraph g;
  auto group = g.group("tile", 256);
  auto bad = g.device("download", group, [](graph::DeviceCall& c) -> cl::Event {
    cl::Buffer b = c.buffer(256);
    std::vector<char> host(1024);
    cl::Event e;  // reads past the buffer's end: CL_INVALID_VALUE
    c.queue().enqueueReadBuffer(b, CL_FALSE, 0, 1024, host.data(), c.wait_list(), &e);
    return e;
  });
  bool ran = false;
  auto after = g.host("after", [&] { ran = true; });
  bad.precede(after);
  graph::Executor ex({&runtime()});
  const auto stats = ex.run(g);
  CHECK_FALSE(ran);
  CHECK(stats.tasks_failed == 1);
  CHECK(stats.tasks_cancelled == 1);
  CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("CL_INVALID_VALUE"), opencl::ClError);
  CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("download"), opencl::ClError);
}

TEST_CASE("cancellation is a state: tasks not yet started are cancelled" *
          doctest::test_suite("host tasks")) {
  graph::CancelToken token;
  graph::TaskGraph g;
  auto first = g.host("first", [&] { token.cancel(); });
  auto second = g.host("second", [] { FAIL("ran after cancel"); });
  first.precede(second);
  graph::Executor ex({&runtime()}, {0, 1, false, &token});
  const auto stats = ex.run(g);
  CHECK(stats.cancelled);
  CHECK(stats.tasks_done == 1);
  CHECK(stats.tasks_cancelled == 1);
  CHECK_NOTHROW(stats.wait());
}

TEST_CASE("a graph that is not cancellable runs to its end, though cancelled meanwhile" *
          doctest::test_suite("host tasks")) {
  graph::CancelToken token;
  graph::TaskGraph g;
  g.set_cancellable(false);
  int ran = 0;
  auto first = g.host("first", [&] {
    token.cancel();
    ++ran;
  });
  auto second = g.host("second", [&] { ++ran; });
  first.precede(second);
  graph::Executor ex({&runtime()}, {0, 1, false, &token});
  const auto stats = ex.run(g);
  CHECK(ran == 2);
  CHECK(stats.tasks_done == 2);
  CHECK_FALSE(stats.cancelled);
  // A cancellable graph after it is cancelled at once.
  graph::TaskGraph next;
  next.host("third", [&] { ++ran; });
  CHECK(ex.run(next).cancelled);
  CHECK(ran == 2);
}

TEST_CASE("a run writes a Chrome trace with every task and a summary") {
  test::ScratchDir dir;
  std::vector<float> in(2048, 1.0f), out(2048);
  graph::TaskGraph g;
  auto chain = scale_tile(g, "tile", in, out, 0, 2048);
  auto host = g.host("encode", [] {});
  chain.download.precede(host);
  graph::Executor ex({&runtime()}, {0, 0, true});
  const auto stats = ex.run(g);
  stats.wait();
  REQUIRE(stats.trace.size() == 4);
  graph::write_chrome_trace(dir.file("trace.json"), stats.trace);
  std::ifstream f(dir.file("trace.json"));
  const auto doc = nlohmann::json::parse(f);
  int complete = 0;
  for (const auto& e : doc["traceEvents"])
    if (e["ph"] == "X") {
      ++complete;
      CHECK(e["dur"].get<double>() >= 0.0);
      CHECK(e["ts"].get<double>() >= 0.0);
    }
  CHECK(complete == 4);
  const std::string summary = stats.summary();
  CHECK(summary.find("tasks 4 (0 failed, 0 cancelled)") != std::string::npos);
  CHECK(summary.find("peak device 0 memory") != std::string::npos);
}

TEST_CASE("host work outside the graphs is in the trace by stage, beside the graphs' tasks") {
  std::vector<float> in(2048, 1.0f), out(2048);
  graph::Executor ex({&runtime()}, {0, 0, true});
  {
    const graph::HostSpan stage(ex, "setup");
    graph::in_span(ex, "decode", graph::HostSpan::Kind::work,
                   [] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); });
    graph::TaskGraph g;
    scale_tile(g, "tile", in, out, 0, 2048);
    ex.run(g).wait();
  }
  // A span on another thread gets its own track; one that an exception leaves is "failed".
  std::thread([&] {
    try {
      const graph::HostSpan span(ex, "write", graph::HostSpan::Kind::work);
      throw std::runtime_error("disk full");
    } catch (const std::exception&) {
    }
  }).join();
  const auto& t = ex.totals();
  const auto find = [&](const std::string& name) {
    const auto it = std::find_if(t.trace.begin(), t.trace.end(),
                                 [&](const graph::TraceEvent& e) { return e.name == name; });
    REQUIRE(it != t.trace.end());
    return *it;
  };
  const auto setup = find("setup"), decode = find("decode"), write = find("write");
  CHECK(setup.track == "host main");
  CHECK(decode.track == "host main");
  CHECK(write.track == "host thread 1");
  CHECK(write.status == "failed");
  CHECK(decode.status == "done");
  // Nested in time, so that Perfetto draws the stage's parts inside it; the graph's tasks lie
  // within the stage too.
  CHECK(setup.start_us <= decode.start_us);
  CHECK(decode.end_us <= setup.end_us);
  CHECK(decode.end_us - decode.start_us >= 19000);
  const auto tile = std::find_if(t.trace.begin(), t.trace.end(), [](const graph::TraceEvent& e) {
    return e.track.find("device") != std::string::npos;
  });
  REQUIRE(tile != t.trace.end());
  CHECK(tile->start_us >= setup.start_us);
  CHECK(tile->end_us <= setup.end_us);
  // Work spans count as host busy; the stage around them does not count twice.
  CHECK(t.host_busy_ms >= 20);
  CHECK(t.host_busy_ms < (setup.end_us - setup.start_us) / 1000 + 5);
  // Without tracing, nothing is recorded but the busy time.
  graph::Executor quiet({&runtime()});
  graph::in_span(quiet, "decode", graph::HostSpan::Kind::work, [] {});
  CHECK(quiet.totals().trace.empty());
}

// Run by ctest with POCL_DEVICES="pthread pthread" (tests/CMakeLists.txt).
TEST_CASE("two devices share the tiles and give the same bytes as one") {
  const auto cpus = test::two_cpu_devices();
  if (cpus.empty()) return;
  opencl::Runtime a(cpus[0], ""), b(cpus[1], "");
  const std::size_t tiles = 12, n = 8192;
  std::vector<float> in(tiles * n), one(tiles * n), two(tiles * n);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = float(i % 313) * 0.37f;
  auto run = [&](std::vector<opencl::Runtime*> devs, std::vector<float>& out) {
    graph::TaskGraph g;
    for (std::size_t t = 0; t < tiles; ++t)
      scale_tile(g, "tile " + std::to_string(t), in, out, t * n, n);
    graph::Executor ex(devs, {3 * 2 * n * sizeof(float)});
    auto stats = ex.run(g);
    stats.wait();
    return stats;
  };
  run({&a}, one);
  const auto stats = run({&a, &b}, two);
  CHECK(stats.groups_per_device.at(0) > 0);
  CHECK(stats.groups_per_device.at(1) > 0);
  CHECK(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)) == 0);
}

// Run by ctest with POCL_DEVICES="pthread pthread" (tests/CMakeLists.txt).
TEST_CASE(
    "two devices: a device preference puts a run's groups, and its host tasks' runs, on one") {
  const auto cpus = test::two_cpu_devices();
  if (cpus.empty()) return;
  opencl::Runtime a(cpus[0], ""), b(cpus[1], "");
  const std::size_t tiles = 6, n = 4096;
  std::vector<float> in(tiles * n), one(tiles * n), pinned(tiles * n);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = float(i % 211) * 0.53f;
  graph::Executor single({&a}), ex({&a, &b}, {3 * 2 * n * sizeof(float)});
  auto tiles_of = [&](std::vector<float>& out) {
    graph::TaskGraph g;
    for (std::size_t t = 0; t < tiles; ++t)
      scale_tile(g, "tile " + std::to_string(t), in, out, t * n, n);
    return g;
  };
  single.run(tiles_of(one)).wait();
  for (int d : {1, 0, 3}) {  // 3: modulo the two devices, device 1
    const auto before = ex.totals().groups_per_device;
    {
      const graph::DevicePreference prefer(d);
      CHECK(graph::DevicePreference::current() == d);
      ex.run(tiles_of(pinned)).wait();
    }
    CHECK(graph::DevicePreference::current() == -1);
    const auto after = ex.totals().groups_per_device;
    const std::size_t on = std::size_t(d % 2);
    CHECK(after.at(on) - (before.empty() ? 0 : before.at(on)) == tiles);
    CHECK(after.at(1 - on) == (before.empty() ? 0 : before.at(1 - on)));
    CHECK(std::memcmp(one.data(), pinned.data(), one.size() * sizeof(float)) == 0);
  }
  // A host task's own runs prefer what its run prefers.
  const auto before = ex.totals().groups_per_device;
  graph::TaskGraph outer;
  outer.host("nested", [&] { ex.run(tiles_of(pinned)).wait(); });
  {
    const graph::DevicePreference prefer(1);
    ex.run(outer).wait();
  }
  CHECK(ex.totals().groups_per_device.at(1) - before.at(1) == tiles);
  CHECK(ex.totals().groups_per_device.at(0) == before.at(0));
}

TEST_CASE(
    "the buffer pool keeps idle buffers up to a quarter of its budget, the longest idle going") {
  graph::BufferPool pool(test::cpu_runtime().context(), 4000);
  const cl::Buffer a = pool.acquire(400), b = pool.acquire(300), c = pool.acquire(500);
  CHECK(pool.allocated() == 1200);
  pool.release(a, 400);
  pool.release(b, 300);
  CHECK(pool.idle() == 700);
  CHECK(pool.allocated() == 1200);
  pool.release(c, 500);  // 1200 idle is past 1000: the 400 idle longest goes
  CHECK(pool.idle() == 800);
  CHECK(pool.allocated() == 800);
  // The sizes kept are reused, not made again; the one let go is.
  const std::size_t made = pool.allocations();
  const cl::Buffer b2 = pool.acquire(300), c2 = pool.acquire(500);
  CHECK(pool.allocations() == made);
  CHECK(pool.idle() == 0);
  const cl::Buffer a2 = pool.acquire(400);
  CHECK(pool.allocations() == made + 1);
  // A buffer larger than the cap alone is still kept for the next of its size.
  pool.release(b2, 300);
  pool.release(c2, 500);
  pool.release(a2, 400);
  const cl::Buffer big = pool.acquire(2000);
  pool.release(big, 2000);
  CHECK(pool.idle() == 2000);
  CHECK(pool.allocated() == 2000);
  CHECK(pool.peak_allocated() <= 4000);
}

TEST_CASE("a group's on_done runs once after its tasks, before its memory goes to the next group") {
  // One group's memory at a time: each group's first task sees every group before it done, so
  // that what on_done lets go of (a chain's table of its buffers) is gone before the pool hands
  // those buffers on.
  const std::size_t n = 1 << 12, groups = 6;
  graph::TaskGraph g;
  std::vector<int> done(groups, 0);
  std::vector<std::size_t> seen_done(groups, 0);
  std::vector<float> out(groups * n, 0.0f);
  for (std::size_t k = 0; k < groups; ++k) {
    const auto group = g.group("group " + std::to_string(k), n * sizeof(float));
    auto buffer = std::make_shared<cl::Buffer>();
    auto fill = g.device("fill", group, [=, &done, &seen_done](graph::DeviceCall& c) {
      seen_done[k] = std::size_t(std::count(done.begin(), done.end(), 1));
      *buffer = c.buffer(n * sizeof(float));
      cl::Event e;
      c.queue().enqueueFillBuffer(*buffer, float(k + 1), 0, n * sizeof(float), c.wait_list(), &e);
      return e;
    });
    auto read = g.device("read", group, [=, &out](graph::DeviceCall& c) {
      cl::Event e;
      c.queue().enqueueReadBuffer(*buffer, CL_FALSE, 0, n * sizeof(float), out.data() + k * n,
                                  c.wait_list(), &e);
      return e;
    });
    fill.precede(read);
    g.on_done(group, [=, &done] {
      ++done[k];
      *buffer = cl::Buffer();  // the group's own reference, let go
    });
  }
  graph::Executor ex({&runtime()}, {n * sizeof(float)});
  ex.run(g).wait();
  for (std::size_t k = 0; k < groups; ++k) {
    CAPTURE(k);
    CHECK(done[k] == 1);
    CHECK(seen_done[k] == k);
    CHECK(out[k * n] == float(k + 1));
    CHECK(out[k * n + n - 1] == float(k + 1));
  }
  CHECK_THROWS_AS(g.on_done(graph::GroupId{}, [] {}), furrow::InternalError);
}

TEST_CASE("a device task of several commands is timed from its first command to its last") {
  // A gather enqueues its kernels, padding rounds and read-back as one task: timed by the
  // returned event alone, the trace showed its read-back's time.
  const std::size_t n = std::size_t(4) << 20;
  std::vector<float> in(n, 1.0f), out(1);
  auto first = std::make_shared<cl::Event>();
  graph::TaskGraph g;
  const auto group = g.group("tile", n * sizeof(float));
  g.device("write, then read a value", group, [&, first](graph::DeviceCall& c) {
    cl::Buffer b = c.buffer(n * sizeof(float));
    c.queue().enqueueWriteBuffer(b, CL_FALSE, 0, n * sizeof(float), in.data(), c.wait_list(),
                                 first.get());
    c.first_command(*first);
    c.first_command(cl::Event());  // the first call counts
    const std::vector<cl::Event> after{*first};
    cl::Event e;
    c.queue().enqueueReadBuffer(b, CL_FALSE, 0, sizeof(float), out.data(), &after, &e);
    return e;
  });
  graph::Executor ex({&runtime()}, {0, 0, true});
  const auto stats = ex.run(g);
  stats.wait();
  const double write_ms = double(first->getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                 first->getProfilingInfo<CL_PROFILING_COMMAND_START>()) /
                          1e6;
  CHECK(write_ms > 0.0);
  CHECK(stats.busy_ms_per_device.at(0) >= write_ms);
  REQUIRE(stats.trace.size() == 1);
  CHECK(stats.trace[0].end_us - stats.trace[0].start_us >= write_ms * 1e3 - 1.0);
  CHECK(out[0] == 1.0f);
}
