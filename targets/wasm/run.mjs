// Runs the paper's bar cases in the tsph WASM module and checks each history checksum against
// the host's run of the same case.
//
//   node targets/wasm/run.mjs WASM HOST_OUT
//
// WASM: the module (targets/wasm/target/wasm32-unknown-unknown/release/tsph_wasm.wasm);
// HOST_OUT: a directory with <case>/summary.json from `tsph run host/cases/<case>.toml`.
// The case parameters are read from host/cases/<case>.toml. Exit code 0 only if all match.
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, "..", "..");
const [wasmPath, hostOut] = process.argv.slice(2);
if (!wasmPath || !hostOut) {
  console.error("usage: node run.mjs WASM HOST_OUT");
  process.exit(2);
}

// The subset of TOML the case files use: [section], key = number | "string" | bool, comments.
function parseCase(text) {
  const out = {};
  let section = null;
  for (const raw of text.split("\n")) {
    const line = raw.replace(/#.*$/, "").trim();
    if (!line) continue;
    const sec = line.match(/^\[\[?([^\]]+)\]\]?$/);
    if (sec) {
      section = sec[1].trim();
      out[section] ??= {};
      continue;
    }
    const kv = line.match(/^([A-Za-z_]+)\s*=\s*(.+)$/);
    if (!kv || !section) throw new Error(`cannot read case line: ${raw}`);
    const v = kv[2].trim();
    out[section][kv[1]] = v.startsWith('"') ? v.slice(1, -1) : v === "true" ? true : v === "false" ? false : Number(v);
  }
  return out;
}

const { instance } = await WebAssembly.instantiate(readFileSync(wasmPath), {});
const w = instance.exports;
let ok = true;
// Each case as its file says (the paper's scheme), and with `scheme.limiter = "monotone"`
// (host run: `tsph run host/cases/<file>.toml --set scheme.limiter=monotone --out HOST_OUT/<name>`).
for (const [name, file, monotone] of [
  ["bar_elastic", "bar_elastic", 0],
  ["bar_perzyna_n0", "bar_perzyna_n0", 0],
  ["bar_elastic_monotone", "bar_elastic", 1],
  ["bar_perzyna_n0_monotone", "bar_perzyna_n0", 1],
]) {
  const c = parseCase(readFileSync(join(root, "host", "cases", `${file}.toml`), "utf8"));
  if (!monotone && c.scheme?.limiter !== "none") throw new Error(`${file}: expected limiter = "none"`);
  const m = c.material;
  const perzyna = m.model === "perzyna";
  const rc = w.tsph_run_bar(
    c.geometry.length, c.geometry.particles, m.density, m.young, perzyna ? 1 : 0,
    m.yield_stress ?? 0, m.hardening ?? 0, m.fluidity ?? 0, m.exponent ?? 0, m.residual_yield ?? 0,
    c.loading.velocity, c.loading.duration, c.time.dt, c.time.end, c.kernel?.h_over_dx ?? 0.6, monotone,
  );
  if (rc !== 0) {
    console.log(`case=${name} error code ${rc}`);
    ok = false;
    continue;
  }
  // A wasm i64 comes back as a signed BigInt: read it as unsigned.
  const sum = BigInt.asUintN(64, w.tsph_checksum()).toString(16).padStart(16, "0");
  const steps = w.tsph_steps();
  const hist = new Float64Array(w.memory.buffer, w.tsph_history_ptr(), w.tsph_history_len());
  const expected = JSON.parse(readFileSync(join(hostOut, name, "summary.json"), "utf8")).checksum;
  const match = sum === expected;
  ok &&= match;
  const mid = Math.round(Number(steps) / 2);
  console.log(`case=${name} steps=${steps} checksum=0x${sum} expected=0x${expected} ${match ? "match" : "MISMATCH"}`);
  console.log(`  sigma(L, t = ${(mid * c.time.dt * 1e3).toFixed(2)} ms) = ${hist[2 * mid].toFixed(1)} Pa`);
}
console.log(ok ? "all checksums match the host" : "checksum mismatch");
process.exit(ok ? 0 : 1);
