#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/task_graph.hpp"
#include "test_support.hpp"

using namespace furrow;

TEST_CASE("precede and succeed record each edge on both of its tasks, and chain" *
          doctest::test_suite("host tasks")) {
  graph::TaskGraph g;
  auto a = g.host("a", [] {});
  auto b = g.host("b", [] {});
  auto c = g.host("c", [] {});
  auto d = g.host("d", [] {});
  a.precede(b).precede(c);  // both edges leave a
  d.succeed(b).succeed(c);  // both edges enter d
  const auto& n = g.nodes();
  REQUIRE(g.size() == 4);
  CHECK(n[a.id()].successors == std::vector<std::size_t>{b.id(), c.id()});
  CHECK(n[a.id()].predecessors.empty());
  CHECK(n[b.id()].predecessors == std::vector<std::size_t>{a.id()});
  CHECK(n[b.id()].successors == std::vector<std::size_t>{d.id()});
  CHECK(n[d.id()].predecessors == std::vector<std::size_t>{b.id(), c.id()});
  CHECK(n[d.id()].successors.empty());
  CHECK(n[c.id()].name == "c");
  CHECK(n[c.id()].kind == graph::TaskGraph::Kind::host);
}

TEST_CASE("groups are numbered from 1 after the default group, which needs no device memory") {
  graph::TaskGraph g;
  REQUIRE(g.groups().size() == 1);
  CHECK(g.groups()[0].bytes == 0);
  const auto t0 = g.group("tile 0", 1000);
  const auto t1 = g.group("tile 1", 2000);
  CHECK(t0.index == 1);
  CHECK(t1.index == 2);
  CHECK(g.groups()[2].name == "tile 1");
  CHECK(g.groups()[2].bytes == 2000);
  auto up = g.device("upload", t1, [](graph::DeviceCall&) { return cl::Event(); });
  auto log = g.host("log", [] {});
  CHECK(g.nodes()[up.id()].kind == graph::TaskGraph::Kind::device);
  CHECK(g.nodes()[up.id()].group.index == 2);
  CHECK(g.nodes()[log.id()].group.index == 0);  // host tasks default to the default group
}

TEST_CASE("an edge to itself, to an earlier task or to no task is refused: no cycle can form" *
          doctest::test_suite("host tasks")) {
  graph::TaskGraph g;
  auto a = g.host("a", [] {});
  auto b = g.host("b", [] {});
  CHECK_THROWS_AS(b.precede(a), InternalError);  // would point back
  CHECK_THROWS_AS(a.precede(a), InternalError);
  CHECK_THROWS_AS(g.edge(0, 7), InternalError);
  CHECK_THROWS_WITH_AS(a.succeed(b), doctest::Contains("earlier task"), InternalError);
  CHECK(g.nodes()[a.id()].successors.empty());  // the refused edges left nothing behind
}

// Random layered DAGs on four host threads: when a task starts, every predecessor has finished.
TEST_CASE("dependencies order execution: no task starts before all of its predecessors end" *
          doctest::test_suite("host tasks")) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const std::size_t n = 150;
    graph::TaskGraph g;
    auto done = std::make_unique<std::atomic<bool>[]>(n);
    std::atomic<int> violations{0};
    std::vector<graph::Task> tasks;
    std::vector<std::vector<std::size_t>> preds(n);
    for (std::size_t i = 0; i < n; ++i) {
      tasks.push_back(g.host("t" + std::to_string(i), [&, i] {
        for (std::size_t p : preds[i])
          if (!done[p]) ++violations;
        done[i] = true;
      }));
      for (int k = 0; k < 3 && i > 0; ++k) {
        const std::size_t p = rng() % i;
        if (std::find(preds[i].begin(), preds[i].end(), p) != preds[i].end()) continue;
        preds[i].push_back(p);
        tasks[p].precede(tasks[i]);
      }
    }
    graph::Executor ex({&test::cpu_runtime()}, {0, 4});
    const auto stats = ex.run(g);
    stats.wait();
    CHECK(violations == 0);
    CHECK(stats.tasks_done == n);
    for (std::size_t i = 0; i < n; ++i) CHECK(done[i]);
  }
}

// Host work before and after a device chain: the host task after the download sees its bytes.
TEST_CASE("a host task after a device task runs once the device command has completed") {
  const std::size_t n = 1 << 12;
  std::vector<float> in(n), out(n, -1.0f);
  graph::TaskGraph g;
  auto group = g.group("tile", 2 * n * sizeof(float));
  auto buffers = std::make_shared<std::vector<cl::Buffer>>();
  auto fill = g.host("fill", [&] {
    for (std::size_t i = 0; i < n; ++i) in[i] = float(i);
  });
  auto up = g.device("upload", group, [&, buffers](graph::DeviceCall& c) {
    buffers->push_back(c.buffer(n * sizeof(float)));
    buffers->push_back(c.buffer(n * sizeof(float)));
    cl::Event e;
    c.queue(opencl::QueueRole::upload)
        .enqueueWriteBuffer((*buffers)[0], CL_FALSE, 0, n * sizeof(float), in.data(), c.wait_list(),
                            &e);
    return e;
  });
  auto k = g.device("scale_add", group, [&, buffers](graph::DeviceCall& c) {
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
  auto down = g.device("download", group, [&, buffers](graph::DeviceCall& c) {
    cl::Event e;
    c.queue(opencl::QueueRole::download)
        .enqueueReadBuffer((*buffers)[1], CL_FALSE, 0, n * sizeof(float), out.data(), c.wait_list(),
                           &e);
    return e;
  });
  std::size_t wrong = n;
  auto check = g.host("check", [&] {
    wrong = 0;
    for (std::size_t i = 0; i < n; ++i) wrong += out[i] != 3.0f * float(i);
  });
  fill.precede(up);
  up.precede(k);
  k.precede(down);
  down.precede(check);
  graph::Executor ex({&test::cpu_runtime()});
  ex.run(g).wait();
  CHECK(wrong == 0);
}

TEST_CASE("exceptions from task functions reach the caller at wait(), naming the task") {
  SUBCASE("a standard exception from a host task becomes InternalError") {
    graph::TaskGraph g;
    g.host("parse header", [] { throw std::runtime_error("bad magic"); });
    graph::Executor ex({&test::cpu_runtime()});
    const auto stats = ex.run(g);
    CHECK(stats.tasks_failed == 1);
    CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("parse header"), InternalError);
    CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("bad magic"), InternalError);
  }
  SUBCASE("a device task's function that throws before enqueueing keeps its error type") {
    graph::TaskGraph g;
    auto group = g.group("tile", 64);
    auto greedy = g.device("greedy upload", group, [](graph::DeviceCall& c) {
      c.buffer(128);  // more than the group declared: a bug, InternalError
      return cl::Event();
    });
    bool ran = false;
    auto after = g.host("after", [&] { ran = true; });
    greedy.precede(after);
    graph::Executor ex({&test::cpu_runtime()});
    const auto stats = ex.run(g);
    CHECK_FALSE(ran);
    CHECK(stats.tasks_cancelled == 1);
    CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("greedy upload"), InternalError);
    CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("declared 64"), InternalError);
  }
  SUBCASE("only the first of several failures is rethrown; every one is recorded") {
    graph::TaskGraph g;
    g.host("first", [] { throw OutputError("disk full"); });
    auto a = g.host("second", [] {});
    auto b = g.host("third", [] { throw InputError("truncated"); });
    a.precede(b);
    graph::Executor ex({&test::cpu_runtime()});
    const auto stats = ex.run(g);
    REQUIRE(stats.failures.size() == 2);
    CHECK(stats.tasks_done == 1);
    const std::string first = stats.failures[0].name;
    CHECK((first == "first" || first == "third"));
    CHECK(stats.failures[1].name == (first == "first" ? "third" : "first"));
    if (first == "first")
      CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("disk full"), OutputError);
    else
      CHECK_THROWS_WITH_AS(stats.wait(), doctest::Contains("truncated"), InputError);
  }
}

TEST_CASE("cancellation: a token cancelled before the run starts no task, and is no error" *
          doctest::test_suite("host tasks")) {
  graph::CancelToken token;
  token.cancel();
  graph::TaskGraph g;
  std::atomic<int> ran{0};
  auto a = g.host("a", [&] { ++ran; });
  auto b = g.host("b", [&] { ++ran; });
  g.host("c", [&] { ++ran; });
  a.precede(b);
  graph::Executor ex({&test::cpu_runtime()}, {0, 2, false, &token});
  const auto stats = ex.run(g);
  CHECK(ran == 0);
  CHECK(stats.cancelled);
  CHECK(stats.tasks_done == 0);
  CHECK(stats.tasks_cancelled == 3);
  CHECK_NOTHROW(stats.wait());
}

TEST_CASE("cancellation mid-run: what ran finished, nothing after the cancel starts" *
          doctest::test_suite("host tasks")) {
  graph::CancelToken token;
  graph::TaskGraph g;
  std::vector<int> ran;
  graph::Task prev;
  for (int i = 0; i < 10; ++i) {
    auto t = g.host("step " + std::to_string(i), [&, i] {
      ran.push_back(i);
      if (i == 3) token.cancel();
    });
    if (i > 0) prev.precede(t);
    prev = t;
  }
  graph::Executor ex({&test::cpu_runtime()}, {0, 2, false, &token});
  const auto stats = ex.run(g);
  CHECK(ran == std::vector<int>{0, 1, 2, 3});
  CHECK(stats.cancelled);
  CHECK(stats.tasks_done == 4);
  CHECK(stats.tasks_cancelled == 6);
  CHECK(stats.tasks_failed == 0);
  CHECK_NOTHROW(stats.wait());
}
