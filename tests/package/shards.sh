#!/usr/bin/env bash
# ctest: `objrecon batch` in 3 shards against one unsharded run of the same list, rerun and
# half-done folders, and `objrecon eval --merge`. Usage: shards.sh OBJRECON WORKDIR
set -euo pipefail
B=$1
W=$2
rm -rf "$W"
mkdir -p "$W/data"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Five short synthetic recordings (5 sequences over 3 shards: 2 + 2 + 1).
for i in 1 2 3 4 5; do
  "$B" synth --out "$W/data/seq$i" --objects 3 --frames 2 --seed "$i" --sensor xtion --threads 1 >/dev/null 2>&1
done
{
  echo "# synthetic sequences, paths relative to this file"
  for i in 1 2 3; do echo "data/seq$i"; done
  echo ""
  echo "data/seq4 --format ycbv"
  echo "data/seq5 --name fifth"
} >"$W/list.txt"
names="seq1 seq2 seq3 seq4 fifth"

"$B" batch --list "$W/list.txt" --out "$W/one" --threads 1 2>"$W/one.log" || { cat "$W/one.log"; fail "unsharded run"; }
for i in 0 1 2; do
  "$B" batch --list "$W/list.txt" --shard "$i/3" --out "$W/three" --threads 1 2>"$W/shard$i.log" ||
    { cat "$W/shard$i.log"; fail "shard $i/3"; }
done

# Every sequence done exactly once, by the shard that owns its list position (p % 3).
pos=0
for n in $names; do
  owner=$((pos % 3))
  for i in 0 1 2; do
    c=$(jq --arg n "$n" '[.sequences[] | select(.name == $n and .status == "done")] | length' \
      "$W/three/shards/shard-$i-of-3.json")
    want=0
    [ "$i" -eq "$owner" ] && want=1
    [ "$c" -eq "$want" ] || fail "$n done $c times by shard $i (owner $owner)"
  done
  pos=$((pos + 1))
done
total=$(jq -s '[.[].sequences[]] | length' "$W"/three/shards/shard-*-of-3.json)
[ "$total" -eq 5 ] || fail "the shards ran $total sequences, not 5"

# The union equals the unsharded run: same frames, objects, points and output digest.
for n in $names; do
  a=$(jq -c '{frames, objects, points, dropped, d: .batch.digest, spec: .batch.spec}' "$W/one/$n/summary.json")
  b=$(jq -c '{frames, objects, points, dropped, d: .batch.digest, spec: .batch.spec}' "$W/three/$n/summary.json")
  [ "$a" = "$b" ] || fail "$n differs: unsharded $a, sharded $b"
  [ "$(jq '.frames' <<<"$a")" -eq 2 ] || fail "$n: not 2 frames"
  [ "$(jq '.points' <<<"$a")" -gt 1000 ] || fail "$n: too few points ($a)"
done

# Merging: both roots give the same per-sequence results.
"$B" eval --merge "$W/one" >/dev/null 2>&1 || fail "merge of the unsharded run"
"$B" eval --merge "$W/three" >"$W/merge.md" 2>"$W/merge.log" || { cat "$W/merge.log"; fail "merge of 3 shards"; }
grep -q "5 sequences in 3 shards, none missed or done twice" "$W/merge.md" || fail "merge report: $(head -3 "$W/merge.md")"
strip='[.sequences[] | {name, frames, objects, points, digest}]'
[ "$(jq -c "$strip" "$W/one/batch-report.json")" = "$(jq -c "$strip" "$W/three/batch-report.json")" ] ||
  fail "merged reports differ"
[ "$(jq '.shard_count' "$W/three/batch-report.json")" -eq 3 ] || fail "shard count"

# Rerunning a shard skips its complete sequences and rewrites nothing of them.
before=$(stat -c %Y.%N "$W/three/seq2/summary.json" "$W/three/seq2/"*.ply | md5sum)
"$B" batch --list "$W/list.txt" --shard 1/3 --out "$W/three" --threads 1 2>"$W/rerun.log" || fail "rerun of shard 1"
[ "$(grep -c 'skipped, complete' "$W/rerun.log")" -eq 2 ] || { cat "$W/rerun.log"; fail "rerun did not skip 2"; }
[ "$(jq '[.sequences[] | select(.status == "skipped")] | length' "$W/three/shards/shard-1-of-3.json")" -eq 2 ] ||
  fail "manifest of the rerun"
after=$(stat -c %Y.%N "$W/three/seq2/summary.json" "$W/three/seq2/"*.ply | md5sum)
[ "$before" = "$after" ] || fail "the rerun touched seq2"

# A half-done folder (no batch summary, a stray file) is redone cleanly.
rm "$W/three/seq3/summary.json"
touch "$W/three/seq3/stray.ply"
"$B" batch --list "$W/list.txt" --shard 2/3 --out "$W/three" --threads 1 2>"$W/redo.log" || fail "redo of shard 2"
grep -q "seq3: done" "$W/redo.log" || { cat "$W/redo.log"; fail "seq3 not redone"; }
[ ! -e "$W/three/seq3/stray.ply" ] || fail "stray file survived the redo"
[ "$(jq -r .batch.digest "$W/three/seq3/summary.json")" = "$(jq -r .batch.digest "$W/one/seq3/summary.json")" ] ||
  fail "redone seq3 differs"

# A missing shard or a sequence done twice stops the merge with a clear message.
mv "$W/three/shards/shard-0-of-3.json" "$W/shard0.json"
if "$B" eval --merge "$W/three" >/dev/null 2>"$W/missing.log"; then fail "merged without shard 0"; fi
grep -q "shard 0 of 3 has not finished" "$W/missing.log" || { cat "$W/missing.log"; fail "message for a missing shard"; }
mv "$W/shard0.json" "$W/three/shards/shard-0-of-3.json"
"$B" batch --list "$W/list.txt" --shard 0/2 --out "$W/three" --threads 1 2>/dev/null || fail "shard 0/2"
if "$B" eval --merge "$W/three" >/dev/null 2>"$W/mixed.log"; then fail "merged shards of 2 and 3"; fi
grep -q "a shard of 2" "$W/mixed.log" || { cat "$W/mixed.log"; fail "message for mixed shard counts"; }

# A sequence that cannot be read fails alone: the others are done, the worker exits 1 naming
# it, and the merge refuses the batch.
printf '%s\n' data/seq1 data/missing >"$W/fail.txt"
if "$B" batch --list "$W/fail.txt" --out "$W/fail" --threads 1 2>"$W/fail.log"; then fail "a failed sequence gave exit 0"; fi
grep -q "missing: FAILED: .*does not exist" "$W/fail.log" || { cat "$W/fail.log"; fail "no FAILED line"; }
grep -q "^error: 1 of the shard's 2 sequences failed (missing)" "$W/fail.log" || fail "no final error line"
[ -f "$W/fail/seq1/summary.json" ] || fail "seq1 not done next to a failing sequence"
if "$B" eval --merge "$W/fail" >/dev/null 2>"$W/fail-merge.log"; then fail "merged a failed batch"; fi
grep -q "sequence 'missing' failed in shard 0" "$W/fail-merge.log" || { cat "$W/fail-merge.log"; fail "merge message"; }

# Bad arguments: one error line, exit 1.
for bad in "--shard 3/3" "--shard x" "--shard 1/0"; do
  # shellcheck disable=SC2086
  if "$B" batch --list "$W/list.txt" $bad --out "$W/bad" 2>"$W/bad.log"; then fail "accepted $bad"; fi
  grep -q "^error: " "$W/bad.log" || fail "no error line for $bad"
done
echo "data/seq1" >"$W/dup.txt"
echo "other/seq1" >>"$W/dup.txt"
if "$B" batch --list "$W/dup.txt" --out "$W/bad" 2>"$W/bad.log"; then fail "accepted two sequences named seq1"; fi
grep -q "two sequences are named 'seq1'" "$W/bad.log" || { cat "$W/bad.log"; fail "duplicate-name message"; }
echo "PASS: 5 sequences, 3 shards = 1 run; rerun skips; half-done redone; failures isolated; merge checks"
