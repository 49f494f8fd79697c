#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/temporary_files.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using furrow::map::AtomicFile;
using furrow::test::ScratchDir;

using furrow::test::entries;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_CASE("the temporary is a hidden file in the destination's folder, named after it") {
  ScratchDir dir;
  AtomicFile file(dir.file("out.exr"));
  const fs::path temp(file.temp_path());
  CHECK(temp.parent_path() == dir.path());
  const std::string prefix =
      ".out.exr.furrow-tmp." + furrow::temporary_host() + "." + std::to_string(getpid()) + ".";
  CHECK(temp.filename().string().rfind(prefix, 0) == 0);
  CHECK(file.final_path() == dir.file("out.exr"));
}

TEST_CASE(
    "a killed run's temporaries go on the next write there, other hosts' and live ones stay") {
  ScratchDir dir;
  // A process id that no longer runs: a child that has exited and been reaped.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  REQUIRE(child > 0);
  int status = 0;
  waitpid(child, &status, 0);
  const std::string host = furrow::temporary_host(), dead = std::to_string(child);
  const std::string stale = dir.file(".a.exr.furrow-tmp." + host + "." + dead + ".0");
  const std::string other_host = dir.file(".b.exr.furrow-tmp.other-node." + dead + ".0");
  const std::string live =
      dir.file(".c.exr.furrow-tmp." + host + "." + std::to_string(getppid()) + ".3");
  const std::string not_ours = dir.file(".d.exr.tmp-" + dead + "-0");
  for (const auto& p : {stale, other_host, live, not_ours}) write_text(p, "partial");
  std::string h;
  long pid = 0;
  CHECK(furrow::parse_temporary_name(fs::path(stale).filename().string(), h, pid));
  CHECK(h == host);
  CHECK(pid == long(child));
  CHECK_FALSE(furrow::parse_temporary_name("out.exr", h, pid));
  {
    AtomicFile file(dir.file("out.exr"));
    write_text(file.temp_path(), "new");
    file.commit();
  }
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(other_host));
  CHECK(fs::exists(live));
  CHECK(fs::exists(not_ours));
  CHECK(read_text(dir.file("out.exr")) == "new");
}

TEST_CASE("two atomic files for one path get distinct temporaries") {
  ScratchDir dir;
  AtomicFile a(dir.file("x.png"));
  AtomicFile b(dir.file("x.png"));
  CHECK(a.temp_path() != b.temp_path());
}

TEST_CASE("commit renames the temporary into place and leaves no temporary behind") {
  ScratchDir dir;
  {
    AtomicFile file(dir.file("out.txt"));
    write_text(file.temp_path(), "new");
    CHECK_FALSE(fs::exists(dir.file("out.txt")));
    file.commit();
    CHECK_FALSE(fs::exists(file.temp_path()));
  }
  CHECK(read_text(dir.file("out.txt")) == "new");
  CHECK(entries(dir.path()) == 1u);
}

TEST_CASE("commit replaces an existing file") {
  ScratchDir dir;
  write_text(dir.file("out.txt"), "old");
  AtomicFile file(dir.file("out.txt"));
  write_text(file.temp_path(), "new");
  file.commit();
  CHECK(read_text(dir.file("out.txt")) == "new");
  CHECK(entries(dir.path()) == 1u);
}

TEST_CASE("an abandoned write removes its temporary and leaves no file under the final name") {
  ScratchDir dir;
  {
    AtomicFile file(dir.file("out.txt"));
    write_text(file.temp_path(), "half a fi");
    CHECK(fs::exists(file.temp_path()));
  }
  CHECK_FALSE(fs::exists(dir.file("out.txt")));
  CHECK(entries(dir.path()) == 0u);
}

TEST_CASE("an abandoned write leaves an existing file untouched") {
  ScratchDir dir;
  write_text(dir.file("out.txt"), "old");
  {
    AtomicFile file(dir.file("out.txt"));
    write_text(file.temp_path(), "half a fi");
  }
  CHECK(read_text(dir.file("out.txt")) == "old");
  CHECK(entries(dir.path()) == 1u);
}

TEST_CASE("a missing destination folder gives OutputError naming it") {
  ScratchDir dir;
  const std::string path = dir.file("no/such/folder/out.exr");
  try {
    AtomicFile file(path);
    FAIL("expected OutputError");
  } catch (const furrow::OutputError& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
    CHECK(std::string(e.what()).find("AtomicFile") != std::string::npos);
    CHECK(e.code() == furrow::ExitCode::output);
  }
  CHECK_THROWS_AS(AtomicFile(""), furrow::OutputError);
  CHECK_THROWS_AS(AtomicFile(dir.path().string()), furrow::OutputError);
}

TEST_CASE("an unwritable destination folder gives OutputError") {
  if (geteuid() == 0) {
    MESSAGE("skipped: running as root, every folder is writable");
    return;
  }
  ScratchDir dir;
  fs::create_directory(dir.path() / "ro");
  fs::permissions(dir.path() / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  CHECK_THROWS_AS(AtomicFile((dir.path() / "ro" / "out.exr").string()), furrow::OutputError);
  fs::permissions(dir.path() / "ro", fs::perms::owner_all);
}

TEST_CASE("a commit that cannot rename gives OutputError naming both paths and cleans up") {
  ScratchDir dir;
  const std::string path = dir.file("out.txt");
  std::string temp;
  {
    AtomicFile file(path);
    temp = file.temp_path();
    write_text(temp, "new");
    // A non-empty folder appears under the final name after the file was opened.
    fs::create_directories(dir.path() / "out.txt" / "child");
    try {
      file.commit();
      FAIL("expected OutputError");
    } catch (const furrow::OutputError& e) {
      CHECK(std::string(e.what()).find(path) != std::string::npos);
      CHECK(std::string(e.what()).find(temp) != std::string::npos);
    }
  }
  CHECK_FALSE(fs::exists(temp));
  CHECK(fs::is_directory(path));
}

TEST_CASE("commit without a written temporary gives OutputError and creates nothing") {
  ScratchDir dir;
  {
    AtomicFile file(dir.file("out.txt"));
    CHECK_THROWS_AS(file.commit(), furrow::OutputError);
  }
  CHECK(entries(dir.path()) == 0u);
}
