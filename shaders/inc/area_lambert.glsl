// Irradiance from a rectangle light on a Lambertian surface. Twins:
// src/shading/area_lambert.rs (lambert_paper, lambert_exact,
// square_linear_integral) and src/shading/moments.rs (the tau_1 moment).
// Each returns the mean kernel g: E = radiance * area * g.

// Integral over the unit square of max(0, z0 + z1 u + z2 v): one clip, fan
// triangles, area times the vertex mean.
float square_linear_integral(float z0, float z1, float z2) {
    PolyUv q = clip_unit_square(vec3(z0, z1, z2), vec3(1.0, 0.0, 0.0));
    float sum = 0.0;
    for (int i = 1; i + 1 < q.n; i++) {
        sum += uv_double_area(q.v[0], q.v[i], q.v[i + 1]) * (q.v[0].z + q.v[i].z + q.v[i + 1].z);
    }
    return sum / 6.0;
}

// The paper's squared distance: centre (mean_model false) or the exact mean
// of |q - p|^2 over the parallelogram.
float distance_sq(vec3 corner, vec3 e1, vec3 e2, vec3 p, bool mean_model) {
    vec3 c = corner + 0.5 * (e1 + e2) - p;
    float d2 = dot(c, c);
    if (mean_model) {
        d2 += (dot(e1, e1) + dot(e2, e2)) / 12.0;
    }
    return d2;
}

// Alnasser and Foroosh, section 3: E ~= I h/d^4 integral max(0, z) du dv,
// the distance |q - p| replaced by the constant d.
float lambert_paper(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, bool mean_model) {
    vec3 nl = normalize(cross(e1, e2));
    float h = dot(nl, p - corner);
    if (!(h > 0.0)) {
        return 0.0;
    }
    float d2 = distance_sq(corner, e1, e2, p, mean_model);
    float i = square_linear_integral(dot(n, corner - p), dot(n, e1), dot(n, e2));
    return h / (d2 * d2) * max(i, 0.0);
}

// The light's corners relative to p (counter-clockwise about its normal).
Poly3 light_polygon(vec3 corner, vec3 e1, vec3 e2, vec3 p) {
    Poly3 q;
    q.n = 4;
    vec3 r = corner - p;
    q.v[0] = r;
    q.v[1] = r + e1;
    q.v[2] = r + e1 + e2;
    q.v[3] = r + e2;
    return q;
}

// Lambert's polygon formula, tau_1 = -1/2 sum_k theta_k u.nu_k, nu_k the unit
// normal of edge k's great circle, from the edge vector (precision for
// short edges) as in polygon_moment.
float polygon_tau1(Poly3 q, vec3 u) {
    float tau = 0.0;
    for (int k = 0; k < q.n; k++) {
        vec3 a = q.v[k];
        vec3 b = q.v[(k + 1 == q.n) ? 0 : k + 1];
        vec3 cr = cross(a, b - a);
        float s = length(cr);
        if (s == 0.0) {
            continue;
        }
        tau -= atan(s, dot(a, b)) * dot(u, cr / s);
    }
    return 0.5 * tau;
}

// Exact irradiance (Lambert 1760; Arvo 1995): the light clipped to the
// horizon n.x >= 0, then tau_1. The f64 twin falls back to quadrature where
// its running error bound says tau_1 cancelled (lights ~1e-6 of their
// distance); the shader has no fallback (see README, GPU methods).
float lambert_exact(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n) {
    vec3 nl = normalize(cross(e1, e2));
    float h = dot(nl, p - corner);
    if (!(h > 0.0)) {
        return 0.0;
    }
    Poly3 q = clip_plane(light_polygon(corner, e1, e2, p), n);
    if (q.n == 0) {
        return 0.0;
    }
    return max(polygon_tau1(q, n), 0.0) / length(cross(e1, e2));
}
