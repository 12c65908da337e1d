/* exercises: standard shadowpoint (RISpec App. A point light + six cube-face shadow maps) -- face chosen by the major axis of L in "shader" space, shadow() in varying branches, vtransform, xcomp/ycomp/zcomp */
/*
 * shadowpoint: pointlight whose light is attenuated by one of six depth maps, one per
 * direction of the light's shader-space axes: sfpx (+x), sfnx (-x), sfpy, sfny, sfpz, sfnz
 * (each a 90-degree view from `from`; the renderer makes them when no file provides them).
 * With every name "" it behaves exactly like pointlight.
 *   samples  number of samples used to filter the shadow map
 *   width    filter width multiplier (blurs shadow edges)
 *   bias     depth bias added to the comparison
 */
light shadowpoint(float intensity = 1; color lightcolor = 1;
                  point from = point "shader" (0, 0, 0);
                  string sfpx = ""; string sfnx = "";
                  string sfpy = ""; string sfny = "";
                  string sfpz = ""; string sfnz = "";
                  float samples = 16;
                  float width = 1;
                  float bias = 0)
{
    illuminate(from) {
        vector Ls = vtransform("shader", L);
        float ax = abs(xcomp(Ls)), ay = abs(ycomp(Ls)), az = abs(zcomp(Ls));
        float occluded = 0;
        /* The face whose axis is the major axis of L (the direction from the light). */
        if (ax >= ay && ax >= az) {
            if (xcomp(Ls) > 0)
                occluded = shadow(sfpx, Ps, "samples", samples, "width", width, "bias", bias);
            else
                occluded = shadow(sfnx, Ps, "samples", samples, "width", width, "bias", bias);
        } else if (ay >= az) {
            if (ycomp(Ls) > 0)
                occluded = shadow(sfpy, Ps, "samples", samples, "width", width, "bias", bias);
            else
                occluded = shadow(sfny, Ps, "samples", samples, "width", width, "bias", bias);
        } else {
            if (zcomp(Ls) > 0)
                occluded = shadow(sfpz, Ps, "samples", samples, "width", width, "bias", bias);
            else
                occluded = shadow(sfnz, Ps, "samples", samples, "width", width, "bias", bias);
        }
        Cl = (1 - occluded) * intensity * lightcolor / (L . L);
    }
}
