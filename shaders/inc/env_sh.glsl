// SH irradiance (Ramamoorthi and Hanrahan 2001). Twin:
// src/shading/env_sh.rs (sh_irradiance; the coefficients come from
// sh_irradiance_gpu_coefficients). env_data[0, (SH_ORDER+1)^2): RGB
// coefficients A_l K_lm (sqrt 2 for m != 0) L_lm, index l^2 + l + m, so
// only the polynomial part of each real basis function is evaluated here.

// E(n) = sum_l A_l sum_m L_lm Y_lm(n): the associated Legendre recurrence
// in z (no Condon-Shortley phase) times Re/Im (x + iy)^m.
vec3 sh_irradiance(vec3 d) {
    vec3 e = vec3(0.0);
    float re = 1.0;
    float im = 0.0;
    float pmm = 1.0; // (2m - 1)!!
    for (int m = 0; m <= SH_ORDER; m++) {
        float p_prev = 0.0;
        float p = pmm;
        for (int l = m; l <= SH_ORDER; l++) {
            if (l > m) {
                float next = (l == m + 1) ? d.z * float(2 * m + 1) * p : (float(2 * l - 1) * d.z * p - float(l + m - 1) * p_prev) / float(l - m);
                p_prev = p;
                p = next;
            }
            // A_l = 0 for odd l > 1: those coefficients are 0 in env_data.
            int base = l * l + l;
            if (m == 0) {
                e += env_data[base].rgb * p;
            } else {
                e += env_data[base + m].rgb * (p * re) + env_data[base - m].rgb * (p * im);
            }
        }
        float r2 = re * d.x - im * d.y;
        float i2 = re * d.y + im * d.x;
        re = r2;
        im = i2;
        pmm *= float(2 * m + 1);
    }
    return e;
}
