// Reads KTX2 files with the ktx-parse package (npm) and checks them against what they must
// hold: vkFormat, sizes, level count, each level's byte length (from the format's texel or
// block size) and bytes (the same level of a DDS file of the same texture, written by
// texgraph's DDS writer), the alignment of each level's offset, the Data Format Descriptor
// and the key/value data. Exits 1 on the first file that differs.
// node check_ktx2.mjs NODE_MODULES_DIR CASES.json
// CASES.json: [{ktx2, dds, vkFormat, width, height, blockBytes (0: uncompressed), texelBytes,
//              colorModel, transferFunction, samples: [[bitOffset, bitLength, channelType], ...]}]
import fs from 'fs';
import path from 'path';
import { pathToFileURL } from 'url';

const modules = process.argv[2];
const { read } = await import(pathToFileURL(path.join(modules, 'ktx-parse', 'dist', 'index.mjs')).href);
const cases = JSON.parse(fs.readFileSync(process.argv[3], 'utf8'));

let failed = false;
function check(file, what, got, want) {
  if (JSON.stringify(got) !== JSON.stringify(want)) {
    console.log(`FAIL ${file}: ${what} is ${JSON.stringify(got)}, expected ${JSON.stringify(want)}`);
    failed = true;
  }
}

for (const c of cases) {
  const bytes = new Uint8Array(fs.readFileSync(c.ktx2));
  const k = read(bytes);
  const f = path.basename(c.ktx2);
  check(f, 'vkFormat', k.vkFormat, c.vkFormat);
  check(f, 'pixelWidth', k.pixelWidth, c.width);
  check(f, 'pixelHeight', k.pixelHeight, c.height);
  check(f, 'pixelDepth', k.pixelDepth, 0);
  check(f, 'faceCount', k.faceCount, 1);
  check(f, 'supercompressionScheme', k.supercompressionScheme, 0);
  const levels = 1 + Math.floor(Math.log2(Math.max(c.width, c.height)));
  check(f, 'levelCount', k.levelCount, levels);
  check(f, 'levels.length', k.levels.length, levels);
  // The DDS file's levels follow its header (148 bytes with the DX10 extension, else 128).
  const dds = new Uint8Array(fs.readFileSync(c.dds));
  const fourcc = String.fromCharCode(...dds.subarray(84, 88));
  let at = fourcc === 'DX10' ? 148 : 128;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const align = c.blockBytes ? Math.max(4, c.blockBytes) : (c.texelBytes % 4 === 0 ? c.texelBytes : 4);
  for (let i = 0; i < k.levels.length; ++i) {
    const w = Math.max(1, c.width >> i), h = Math.max(1, c.height >> i);
    const length = c.blockBytes ? Math.ceil(w / 4) * Math.ceil(h / 4) * c.blockBytes : w * h * c.texelBytes;
    const level = k.levels[i];
    check(f, `level ${i} byte length`, level.levelData.byteLength, length);
    check(f, `level ${i} uncompressedByteLength`, level.uncompressedByteLength, length);
    // The level index entry itself: 80-byte header, then 24 bytes a level.
    const offset = Number(view.getBigUint64(80 + 24 * i, true));
    check(f, `level ${i} offset alignment (${align})`, offset % align, 0);
    if (i > 0) {
      const previous = Number(view.getBigUint64(80 + 24 * (i - 1), true));
      check(f, `level ${i} stored before level ${i - 1}`, offset < previous, true);
    }
    const same = Buffer.compare(Buffer.from(level.levelData), Buffer.from(dds.subarray(at, at + length))) === 0;
    check(f, `level ${i} bytes equal the DDS file's`, same, true);
    at += length;
  }
  check(f, 'DDS file fully compared', at, dds.byteLength);
  const d = k.dataFormatDescriptor;
  check(f, 'DFD blocks', d.length, 1);
  check(f, 'DFD vendorId, descriptorType, versionNumber', [d[0].vendorId, d[0].descriptorType, d[0].versionNumber], [0, 0, 2]);
  check(f, 'DFD colorModel', d[0].colorModel, c.colorModel);
  check(f, 'DFD colorPrimaries', d[0].colorPrimaries, 1);
  check(f, 'DFD transferFunction', d[0].transferFunction, c.transferFunction);
  check(f, 'DFD texelBlockDimension', d[0].texelBlockDimension, c.blockBytes ? [3, 3, 0, 0] : [0, 0, 0, 0]);
  check(f, 'DFD bytesPlane', d[0].bytesPlane, [c.blockBytes || c.texelBytes, 0, 0, 0, 0, 0, 0, 0]);
  check(f, 'DFD samples', d[0].samples.map((s) => [s.bitOffset, s.bitLength, s.channelType]), c.samples);
  const text = (v) => (typeof v === 'string' ? v : new TextDecoder().decode(v)).replace(/\0$/, '');
  check(f, 'KTXorientation', text(k.keyValue.KTXorientation), 'rd');
  check(f, 'KTXwriter', text(k.keyValue.KTXwriter), 'texgraph');
  if (!failed) console.log(`${f}: vkFormat ${k.vkFormat}, ${k.pixelWidth}x${k.pixelHeight}, ${k.levelCount} levels: ok`);
}
process.exit(failed ? 1 : 0);
