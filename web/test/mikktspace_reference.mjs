// The reference MikkTSpace for furrow's golden test (tests/mikktspace_golden.cpp): reads
// BASE.position.f32, BASE.normal.f32 and BASE.uv.f32 (unindexed corners, little-endian float32,
// 3, 3 and 2 per corner), writes BASE.tangent.f32 (4 per corner: xyz and the bitangent sign) from
// npm `mikktspace`, a WebAssembly build of the reference implementation.
//
//   node web/test/mikktspace_reference.mjs BASE
import { readFileSync, writeFileSync } from 'node:fs';
import { generateTangents } from 'mikktspace';

const base = process.argv[2];
if (!base) {
  console.error('usage: node mikktspace_reference.mjs BASE');
  process.exit(2);
}
const floats = (suffix) => {
  const b = readFileSync(`${base}.${suffix}.f32`);
  return new Float32Array(b.buffer, b.byteOffset, b.byteLength / 4);
};
const position = floats('position'), normal = floats('normal'), uv = floats('uv');
if (position.length !== normal.length || position.length / 3 !== uv.length / 2) {
  console.error(`${base}: ${position.length / 3} positions, ${normal.length / 3} normals and ` +
                `${uv.length / 2} UVs, expected one of each per corner`);
  process.exit(2);
}
const tangents = generateTangents(position, normal, uv);
writeFileSync(`${base}.tangent.f32`, Buffer.from(tangents.buffer, tangents.byteOffset,
                                                 tangents.byteLength));
