#!/usr/bin/python3
"""Artefact checks of a refined AOV against the unrefined one of the same photo (docs/refine.md).

Usage: refine_artefacts.py FIT.exr REFINED.exr [REFINED_OTHER_THREADS.exr]

Independent of the library's own statistics, it reads the pixels and checks, over the matte
(mask.A > 0): every N, P, Z finite; |P.Z_refined - P.Z_fit| <= 10 mm x the face's scale (px/mm,
the norm of the first row of facerelight:camera's 3x3 part); no normal turned by more than 30
degrees within 3 px of the matte edge (distance to the nearest pixel with mask.A <= 0.5); Z =
max(P.Z) + 1 - P.Z on the face; and, with a third file, bit-identical pixels (another --threads).
Prints one line 'OK ...' or 'FAIL ...'; exit 1 on a violation."""
import sys
import numpy as np
import OpenImageIO as oiio


def load(path):
    inp = oiio.ImageInput.open(path)
    if not inp:
        fail(f'cannot open {path}: {oiio.geterror()}')
    spec = inp.spec()
    px = inp.read_image(0, 0, 0, spec.nchannels, 'float')
    inp.close()
    return spec, {n: px[..., i] for i, n in enumerate(spec.channelnames)}


def fail(msg):
    print('FAIL', msg)
    sys.exit(1)


def edge_distance(inside):
    """Euclidean distance (px) of every pixel to the nearest pixel that is not inside."""
    h, w = inside.shape
    ys, xs = np.nonzero(~inside)
    out = np.zeros((h, w))
    iy, ix = np.nonzero(inside)
    # Only the pixels near the edge matter (<= 3 px): test candidates in a 9 x 9 window.
    d = np.full(iy.shape, np.inf)
    pad = np.pad(~inside, 4, constant_values=True)
    for dy in range(-4, 5):
        for dx in range(-4, 5):
            hit = pad[iy + 4 + dy, ix + 4 + dx]
            d = np.where(hit, np.minimum(d, np.hypot(dx, dy)), d)
    out[iy, ix] = d
    return out


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        sys.exit(2)
    spec_a, a = load(sys.argv[1])
    spec_b, b = load(sys.argv[2])
    cam = np.array(spec_b.getattribute('facerelight:camera'), dtype=np.float64)
    scale = float(np.linalg.norm(cam[:3]))
    face = b['mask.A'] > 0
    if not face.any():
        fail('empty matte')
    for c in ['N.X', 'N.Y', 'N.Z', 'P.Z', 'Z']:
        if not np.isfinite(b[c][face]).all():
            fail(f'non-finite {c} in the matte')
    dz = np.abs(b['P.Z'] - a['P.Z'])[face]
    bound = 10.0 * scale
    if dz.max() > bound * (1 + 1e-3):
        fail(f'P.Z changed by {dz.max():.2f} px > 10 mm x {scale:.3f} px/mm = {bound:.2f} px')
    na = np.stack([a['N.X'], a['N.Y'], a['N.Z']], -1)
    nb = np.stack([b['N.X'], b['N.Y'], b['N.Z']], -1)
    cosang = np.sum(na * nb, -1) / np.maximum(
        np.linalg.norm(na, axis=-1) * np.linalg.norm(nb, axis=-1), 1e-12)
    ang = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    dist = edge_distance(b['mask.A'] > 0.5)
    near = face & (dist <= 3.0)
    edge = float(ang[near].max()) if near.any() else 0.0
    if edge > 30.0:
        fail(f'a normal within 3 px of the matte edge turned by {edge:.1f} deg > 30')
    zmax = b['P.Z'][face].max()
    zerr = np.abs(b['Z'][face] - (zmax + 1 - b['P.Z'][face])).max()
    if zerr > 1e-3 * max(1.0, abs(zmax)):
        fail(f'Z is not max(P.Z) + 1 - P.Z (off by {zerr:.4g})')
    same = ''
    if len(sys.argv) > 3:
        _, c = load(sys.argv[3])
        for n in b:
            if n not in c or not np.array_equal(b[n], c[n], equal_nan=True):
                fail(f'channel {n} differs between thread counts')
        same = ', bit-identical across threads'
    print(f'OK max |dP.Z| {dz.max():.2f} px = {dz.max() / scale:.2f} mm (bound 10), '
          f'mean normal change {ang[face].mean():.2f} deg, max {ang[face].max():.1f}, '
          f'within 3 px of the edge {edge:.2f} deg{same}')


main()
