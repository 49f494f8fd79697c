#!/usr/bin/env bash
# ctest docs.references: every reference to the repository's own docs resolves, and nothing
# cites the project notes outside the repository instead.
#
#   bash tests/check_doc_references.sh REPOSITORY_ROOT
#
# Scans src include tools kernels benchmarks tests cmake CMakeLists.txt README.md docs/*.md for
# the reference forms of docs/architecture.md "House style":
#   docs/FILE.md N.N          a numbered heading of docs/FILE.md ("## 4. ...", "### 4.3 ...");
#                             also "N.N-N.N", "N to N", "N and N", "N, N.N" for several
#   docs/FILE.md "Heading"    a heading whose text (with or without its number) is "Heading"
#   docs/FILE.md              the file alone: it must exist
# and fails on:
#   - a file or heading that does not exist, or a reference split over two lines;
#   - a citation of the notes outside the repository by their upper-case names: anywhere in
#     code; in README.md and docs/*.md unless written ../shared/NAME, on a "Follows NAME ..."
#     line, or inside the docs page that rewrites that note (docs/method.md for the method);
#   - a heading of docs/method.md without its "Follows METHOD.md <same section>." line and,
#     where ../shared/METHOD.md is present, a section of it that docs/method.md does not follow
#     (or one that docs/method.md follows and it lacks), so that the two cannot drift apart.
# Prints each problem as FILE:LINE: ... and exits 1; else prints
# "doc references: ok (N references)".
set -euo pipefail

root=${1:?usage: check_doc_references.sh REPOSITORY_ROOT}
cd "$root"
self=tests/check_doc_references.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The headings of docs/*.md, outside code fences: FILE<TAB>text<TAB>TEXT for the whole text and
# the text after a number, FILE<TAB>num<TAB>N for a numbered one.
for f in docs/*.md; do
  awk -v f="$f" '
    /^```/ { fence = !fence; next }
    fence { next }
    /^#+[ \t]/ {
      t = $0
      sub(/^#+[ \t]+/, "", t)
      sub(/[ \t]+$/, "", t)
      print f "\ttext\t" t
      if (match(t, /^[0-9]+(\.[0-9]+)*\.?[ \t]/)) {
        n = substr(t, 1, RLENGTH)
        sub(/[ \t]+$/, "", n)
        sub(/\.$/, "", n)
        rest = substr(t, RLENGTH + 1)
        sub(/^[ \t]+/, "", rest)
        print f "\tnum\t" n
        print f "\ttext\t" rest
      }
    }' "$f"
done >"$tmp/headings"

# The text files to scan.
{
  find src include tools kernels benchmarks tests cmake -type f 2>/dev/null || true
  echo CMakeLists.txt
  echo README.md
  ls docs/*.md
} | sort -u | while read -r f; do
  if [ "$f" != "$self" ] && [ -f "$f" ] && grep -Iq . "$f"; then echo "$f"; fi
done >"$tmp/files"

mapfile -t files <"$tmp/files"
status=0

awk -v headings="$tmp/headings" -v count_file="$tmp/count" '
  BEGIN {
    FS = "\t"
    while ((getline line < headings) > 0) {
      split(line, h, "\t")
      have[h[1] SUBSEP h[2] SUBSEP h[3]] = 1
    }
    close(headings)
    FS = " "
    refs = 0
    bad = 0
  }
  function report_at(lineno, msg) {
    print FILENAME ":" lineno ": " msg
    bad++
  }
  function report(msg) { report_at(FNR, msg) }
  function exists(file,   line, r) {
    if (!(file in known)) {
      r = (getline line < file)
      known[file] = (r >= 0)
      if (r >= 0) close(file)
    }
    return known[file]
  }
  function check_num(file, n) {
    refs++
    if (exists(file) && !((file SUBSEP "num" SUBSEP n) in have))
      report(file " " n ": no heading numbered " n " in " file)
  }
  function check_text(file, t) {
    refs++
    if (exists(file) && !((file SUBSEP "text" SUBSEP t) in have))
      report(file " \"" t "\": no heading \"" t "\" in " file)
  }
  FNR == 1 { pending = "" }
  {
    line = $0
    # A reference whose file name ended the previous line and whose section starts this one.
    if (pending != "") {
      l = line
      sub(/^[ \t]*(\/\/+|#+|\*+|--)?[ \t]*/, "", l)
      if (l ~ /^[0-9]/ || l ~ /^"/)
        report_at(FNR - 1, pending ": the reference is split over two lines; keep it on one")
      pending = ""
    }
    code = (FILENAME !~ /^docs\// && FILENAME != "README.md")

    # Citations of the notes outside the repository.
    s = line
    while (match(s, /(METHOD|PERFORMANCE|ARCHITECTURE)\.md/)) {
      name = substr(s, RSTART, RLENGTH)
      before = substr(s, 1, RSTART - 1)
      ok = 0
      if (!code) {
        if (before ~ /\.\.\/shared\/$/) ok = 1
        else if (line ~ /^Follows (METHOD|PERFORMANCE|ARCHITECTURE)\.md/) ok = 1
        else if (FILENAME == "docs/" tolower(name)) ok = 1
      }
      if (!ok)
        report(name " is outside the repository; cite docs/" tolower(name) " and a section")
      s = substr(s, RSTART + RLENGTH)
    }

    # References to docs/*.md.
    s = line
    while (match(s, /docs\/[A-Za-z0-9_.-]+\.md/)) {
      file = substr(s, RSTART, RLENGTH)
      rest = substr(s, RSTART + RLENGTH)
      s = rest
      if (!exists(file)) {
        refs++
        report(file ": no such file")
        continue
      }
      if (match(rest, /^ [0-9]+(\.[0-9]+)*/)) {
        check_num(file, substr(rest, 2, RLENGTH - 1))
        more = substr(rest, RLENGTH + 1)
        while (match(more, /^(-| to | and )[0-9]+(\.[0-9]+)*/) ||
               match(more, /^, [0-9]+\.[0-9]+(\.[0-9]+)*/)) {
          n = substr(more, 1, RLENGTH)
          sub(/^(-| to | and |, )/, "", n)
          check_num(file, n)
          more = substr(more, RLENGTH + 1)
        }
      } else if (match(rest, /^ "[^"]+"/)) {
        check_text(file, substr(rest, 3, RLENGTH - 3))
      } else {
        refs++
        if (rest ~ /^[ \t]*$/) pending = file
      }
    }
  }
  END {
    print refs > count_file
    exit (bad > 0 ? 1 : 0)
  }' "${files[@]}" || status=1

# docs/method.md: every heading says which section of METHOD.md it follows, the same one.
awk -v ids="$tmp/followed" '
  /^```/ { fence = !fence; next }
  fence { next }
  function close_heading() {
    if (heading != "" && !followed)
      print hline ": heading \"" heading "\" has no \"Follows METHOD.md ...\" line"
  }
  /^##+[ \t]/ {
    close_heading()
    heading = $0
    sub(/^#+[ \t]+/, "", heading)
    hline = FNR
    followed = 0
    num = ""
    text = heading
    if (match(heading, /^[0-9]+(\.[0-9]+)*\.?[ \t]/)) {
      num = substr(heading, 1, RLENGTH)
      sub(/[ \t]+$/, "", num)
      sub(/\.$/, "", num)
    }
    next
  }
  /^Follows METHOD\.md / {
    id = $0
    sub(/^Follows METHOD\.md /, "", id)
    if (match(id, /^[0-9]+(\.[0-9]+)*/)) {
      id = substr(id, 1, RLENGTH)
      if (id != num) print FNR ": follows METHOD.md " id " under heading \"" heading "\""
    } else if (match(id, /^"[^"]+"/)) {
      id = substr(id, 2, RLENGTH - 2)
      if (num != "" || id != text)
        print FNR ": follows METHOD.md \"" id "\" under heading \"" heading "\""
    } else {
      print FNR ": a Follows line without a section number or a quoted heading"
    }
    if (heading == "") print FNR ": a Follows line before any heading"
    followed = 1
    print (num != "" ? num : "\"" id "\"") > ids
  }
  END { close_heading() }
' docs/method.md >"$tmp/follows_problems"
touch "$tmp/followed"
if [ -s "$tmp/follows_problems" ]; then
  while read -r problem; do echo "docs/method.md:$problem"; done <"$tmp/follows_problems"
  status=1
fi

# Where the project notes are present: METHOD.md's sections and docs/method.md's agree.
method=../shared/METHOD.md
if [ -r "$method" ]; then
  # METHOD.md's sections: "## N." headings, their top-level "K." items as N.K, and the
  # unnumbered "## Text" headings.
  awk '
    /^```/ { fence = !fence; next }
    fence { next }
    /^## / {
      t = $0
      sub(/^## /, "", t)
      if (match(t, /^[0-9]+\./)) { section = substr(t, 1, RLENGTH - 1); print section }
      else { section = ""; print "\"" t "\"" }
      next
    }
    section != "" && /^[0-9]+\. / { k = $1; sub(/\.$/, "", k); print section "." k }
  ' "$method" >"$tmp/method_ids"
  cp "$tmp/followed" "$tmp/followed_ids"
  while read -r id; do
    case "$id" in
      \"*)
        found=0
        while read -r f; do
          case "$f" in \"*) prefix=${f%\"}; case "$id" in "$prefix"*) found=1 ;; esac ;; esac
        done <"$tmp/followed_ids"
        ;;
      *) grep -qxF "$id" "$tmp/followed_ids" && found=1 || found=0 ;;
    esac
    if [ "$found" = 0 ]; then
      echo "docs/method.md: no section follows METHOD.md $id ($method)"
      status=1
    fi
  done <"$tmp/method_ids"
  while read -r f; do
    case "$f" in
      \"*)
        prefix=${f%\"}
        found=0
        while read -r id; do
          case "$id" in "$prefix"*) found=1 ;; esac
        done <"$tmp/method_ids"
        ;;
      *) grep -qxF "$f" "$tmp/method_ids" && found=1 || found=0 ;;
    esac
    if [ "$found" = 0 ]; then
      echo "docs/method.md: follows METHOD.md $f, which $method does not have"
      status=1
    fi
  done <"$tmp/followed_ids"
fi

if [ "$status" != 0 ]; then
  echo "doc references: FAILED (the lines above)"
  exit 1
fi
echo "doc references: ok ($(cat "$tmp/count") references)"
