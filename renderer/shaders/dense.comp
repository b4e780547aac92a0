// QuadStack GL — the dense-grid baseline: a 3D texture of value indices walked by the
// voxel DDA of Amanatides & Woo (1987), the GPU counterpart of the dense baseline's CPU
// ray caster (converters/baselines/dense.cpp). Crossings are computed from the voxel
// index with planeT, never accumulated, so the pieces are the canonical ones of
// qs/render.h and the image is the QuadStack ray caster's.

layout(binding = 0) uniform usampler3D uVolume;  // value index per voxel (texel table index)

void main() {
    ivec2 px;
    if (!makeRay(px)) return;
    const vec2 rr = clipRange();
    if (rr.x < rr.y) {
        const float ta = rr.x, tb = rr.y;
        ivec3 p;
        vec3 next;
        for (int a = 0; a < 3; ++a) {
            p[a] = clamp(slabAfter(a, ta), uClipLo[a], uClipHi[a] - 1);
            next[a] = slabExit(a, p[a]);
        }
        uint key = kNoKey;
        vec4 tex = vec4(0.0);
        float t = ta;
        for (;;) {
            const float te = min(min(next.x, next.y), min(next.z, tb));
            if (te > t) {
                const uint v = texelFetch(uVolume, p, 0).r;
                if (v != key) {
                    key = v;
                    tex = tfTexel[v];
                }
                if (sinkAdd(key, tex, t, te, kAxisVoxel, p)) break;
            }
            if (te >= tb) break;
            const int a = next.x == te ? 0 : next.y == te ? 1 : 2;
            p[a] += rPos[a] ? 1 : -1;
            if (p[a] < uClipLo[a] || p[a] >= uClipHi[a]) break;
            next[a] = slabExit(a, p[a]);
            t = te;
        }
    }
    sinkFinish(px);
}
