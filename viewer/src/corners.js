// The corner rules of the library (src/invariants/quadrilateral.cpp resolveCorners, module.cpp), reproduced so
// that a static page refuses what `conformod module --corners` refuses, with the same message (the browser test
// compares the strings with the CLI's).

/// Position of every boundary vertex on its loop: loopOf[v] (-1 inside), indexOnLoop[v].
export function boundaryIndex(loops, nVertices) {
  const loopOf = new Int32Array(nVertices).fill(-1), indexOnLoop = new Int32Array(nVertices).fill(-1);
  loops.forEach((loop, l) => loop.forEach((v, i) => { loopOf[v] = l; indexOnLoop[v] = i; }));
  return { loops, loopOf, indexOnLoop };
}

/// null if the corners (internal ids p1..p4) are accepted, else the library's message.
/// method: "quadrilateral" | "annulus" | "circle_domain" | "period_matrix"; inputIds: internal -> input id.
/// As the CLI names the field: `--corners P1,P2,P3,P4: reason`.
export function cornerError(corners, boundary, inputIds, method) {
  const reason = cornerRefusal(corners, boundary, inputIds, method);
  return reason === null ? null : `--corners ${corners.map((c) => inputIds[c]).join(',')}: ${reason}`;
}

function cornerRefusal(corners, boundary, inputIds, method) {
  const loops = `${boundary.loops.length} boundary loop${boundary.loops.length === 1 ? '' : 's'}`;
  if (method === 'annulus') return `applies to disks only; this mesh is an annulus with ${loops}`;
  if (method === 'period_matrix') return 'applies to disks only; this mesh gets a period matrix';
  if (method !== 'quadrilateral') return `applies to disks only; this mesh is a circle domain with ${loops}`;
  const id = (k) => inputIds[corners[k]];
  for (let k = 0; k < 4; ++k)
    if (boundary.loopOf[corners[k]] < 0) return `corner p${k + 1} = vertex ${id(k)} is not a boundary vertex`;
  for (let a = 0; a < 4; ++a)
    for (let b = a + 1; b < 4; ++b)
      if (corners[a] === corners[b]) return `corners p${a + 1} and p${b + 1} are the same vertex (${id(a)})`;
  for (let k = 1; k < 4; ++k)
    if (boundary.loopOf[corners[k]] !== boundary.loopOf[corners[0]])
      return `corners must lie on one boundary loop; p1 and p${k + 1} do not`;
  const n = boundary.loops[boundary.loopOf[corners[0]]].length;
  const pos = corners.map((c) => boundary.indexOnLoop[c]);
  const offset = (k, dir) => ((((pos[k] - pos[0]) * dir) % n) + n) % n;
  for (const dir of [1, -1])
    if (offset(1, dir) < offset(2, dir) && offset(2, dir) < offset(3, dir)) return null;
  return 'corners are not in cyclic order along the boundary loop (in either direction)';
}

/// The four boundary arcs p1->p2, p2->p3, p3->p4, p4->p1 (internal ids, inclusive) of accepted corners.
export function cornerArcs(corners, boundary) {
  const loop = boundary.loops[boundary.loopOf[corners[0]]], n = loop.length;
  const pos = corners.map((c) => boundary.indexOnLoop[c]);
  const off = (k, dir) => ((((pos[k] - pos[0]) * dir) % n) + n) % n;
  const dir = off(1, 1) < off(2, 1) && off(2, 1) < off(3, 1) ? 1 : -1;
  const arcs = [];
  for (let k = 0; k < 4; ++k) {
    const arc = [];
    for (let p = pos[k]; ; p = (((p + dir) % n) + n) % n) {
      arc.push(loop[p]);
      if (p === pos[(k + 1) % 4]) break;
    }
    arcs.push(arc);
  }
  return arcs;
}
