// SH irradiance (Ramamoorthi and Hanrahan 2001). Twin:
// src/shading/env_sh.rs (sh_basis, sh_irradiance_factor, sh_irradiance).
// env_data[0, (SH_ORDER+1)^2): RGB coefficients, index l^2 + l + m.

float factorial_(int n) {
    float r = 1.0;
    for (int k = 2; k <= n; k++) {
        r *= float(k);
    }
    return r;
}

float sh_irradiance_factor(int l) {
    if (l == 0) {
        return PI;
    }
    if (l == 1) {
        return 2.0 * PI / 3.0;
    }
    if (l % 2 == 1) {
        return 0.0;
    }
    float sign = ((l / 2 - 1) % 2 == 0) ? 1.0 : -1.0;
    return 2.0 * PI * sign / float((l + 2) * (l - 1)) * factorial_(l) / (pow(2.0, float(l)) * factorial_(l / 2) * factorial_(l / 2));
}

// E(n) = sum_l A_l sum_m L_lm Y_lm(n), the real orthonormal basis without
// Condon-Shortley phase, from Cartesian n (Legendre recurrence in z times
// Re/Im (x + iy)^m).
vec3 sh_irradiance(vec3 d) {
    vec3 e = vec3(0.0);
    float re = 1.0;
    float im = 0.0;
    for (int m = 0; m <= SH_ORDER; m++) {
        float p_prev = 0.0;
        float p = 1.0;
        for (int k = 1; k <= m; k++) {
            p *= float(2 * k - 1);
        }
        for (int l = m; l <= SH_ORDER; l++) {
            if (l > m) {
                float next = (l == m + 1) ? d.z * float(2 * m + 1) * p : (float(2 * l - 1) * d.z * p - float(l + m - 1) * p_prev) / float(l - m);
                p_prev = p;
                p = next;
            }
            float a = sh_irradiance_factor(l);
            if (a == 0.0) {
                continue;
            }
            float k = sqrt(float(2 * l + 1) / (4.0 * PI) * factorial_(l - m) / factorial_(l + m));
            int base = l * l + l;
            if (m == 0) {
                e += a * env_data[base].rgb * (k * p);
            } else {
                e += a * env_data[base + m].rgb * (1.41421356 * k * p * re);
                e += a * env_data[base - m].rgb * (1.41421356 * k * p * im);
            }
        }
        float r2 = re * d.x - im * d.y;
        float i2 = re * d.y + im * d.x;
        re = r2;
        im = i2;
    }
    return e;
}
