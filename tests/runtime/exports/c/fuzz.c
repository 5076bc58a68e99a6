/* Loop-style fuzz of the generated C controller: random configurations, commands and ticks, among them
 * NaN, infinite, negative, huge and denormal dt, speeds and distances, speeds beyond the table.
 * After every call every setpoint must be finite and inside its joint's range; run it under
 * -fsanitize=address,undefined. Usage: fuzz SEED COUNT; prints "inputs N" and the counts of what it did.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "gait.h"

static unsigned long long state = 88172645463325252ULL;
static unsigned long long next(void) {                 /* xorshift64 */
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
}
static double uniform(void) { return (double)(next() >> 11) / 9007199254740992.0; }
static double pick(const double *values, int n) { return values[next() % (unsigned long long)n]; }

static const double odd[] = {NAN, -NAN, HUGE_VAL, -HUGE_VAL, 1e300, -1e300, DBL_MAX, -DBL_MAX, 1e30, -1e30, 3.5e38,
                             1e-310, -1e-310, 4.9e-324, FLT_MIN, 1e-45, 0.0, -0.0, 1e-9, 0.1, 0.2, 1e6, -5.0};
static const int odd_count = (int)(sizeof odd / sizeof odd[0]);

static double hostile = 0.01;                          /* each value's chance of being a hostile one */
static gd_real value(double usual) {                    /* mostly the usual value, sometimes a hostile one */
    double x = uniform() < hostile ? pick(odd, odd_count) : usual;
    if (x != x) return (gd_real)NAN;
    if (x > 1e30) return x == HUGE_VAL ? (gd_real)HUGE_VAL : (gd_real)1e30;
    if (x < -1e30) return x == -HUGE_VAL ? (gd_real)-HUGE_VAL : (gd_real)-1e30;
    return (gd_real)x;
}

static const double lows[GD_JOINTS] = {@LOWS@};
static const double highs[GD_JOINTS] = {@HIGHS@};

static void check(const gd_setpoints *s, long input) {
    int k;
    int bad = !isfinite(s->time_s) || !isfinite(s->phase_fraction) || !isfinite(s->speed_mps)
           || !isfinite(s->measured_speed_mps) || s->phase_fraction < 0 || s->phase_fraction > 1;
    for (k = 0; k < GD_JOINTS; ++k) {
        double a = (double)s->angles_deg[k];
        if (!isfinite(a) || a < lows[k] || a > highs[k]) bad = 1;
    }
    if (bad) {
        printf("BAD input %ld: fraction %g speed %g angles", input, (double)s->phase_fraction, (double)s->speed_mps);
        for (k = 0; k < GD_JOINTS; ++k) printf(" %g", (double)s->angles_deg[k]);
        printf("\n");
        exit(1);
    }
}

int main(int argc, char **argv) {
    static gd_controller c;
    gd_config config;
    gd_setpoints s;
    long count = argc > 2 ? atol(argv[2]) : 100000, input = 0, ticks = 0, faults = 0, commands = 0, runs = 0;
    long emergencies = 0, refused = 0;
    int k;
    state ^= (unsigned long long)(argc > 1 ? atol(argv[1]) : 1) * 0x9E3779B97F4A7C15ULL;
    while (input < count) {
        /* a new run: a random configuration (sometimes a bad one) */
        double v_top = (double)gd_table_top_speed_mps(), speed = 0.0, distance = 0.0, target = uniform() * 1.3 * v_top;
        static const double rates[] = {0.0, 0.0003, 0.003, 0.03};
        int use_distance = uniform() < 0.3, length = 200 + (int)(next() % 3000);
        hostile = pick(rates, 4);
        gd_default_config(&config);
        config.speed_filter_hz = uniform() < 0.2 ? (gd_real)0.0 : value(0.5 + 10.0 * uniform());
        if (uniform() < 0.5) {
            for (k = 0; k < GD_JOINTS; ++k) {
                config.max_velocity_dps[k] = value(50.0 + 1000.0 * uniform());
                config.max_accel_dps2[k] = value(500.0 + 20000.0 * uniform());
            }
        }
        if (uniform() < 0.3) {
            for (k = 0; k < GD_JOINTS; ++k) {
                config.emergency_velocity_dps[k] = value(50.0 + 1000.0 * uniform());
                config.emergency_accel_dps2[k] = value(500.0 + 20000.0 * uniform());
            }
        }
        if (uniform() < 0.1) config.start_distance_m = value(0.005);
        ++input;
        if (gd_init(&c, &config, value(uniform() * 10.0 - 5.0)) != GD_OK) {
            ++refused;
            gd_default_config(&config);
            if (gd_init(&c, &config, (gd_real)0.0) != GD_OK) { printf("BAD: default config refused\n"); return 1; }
        }
        ++runs;
        for (k = 0; k < length && input < count; ++k) {
            double r = uniform(), dt = 0.001;
            int status;
            ++input;
            if (r < 0.01) {
                int which = (int)(next() % 6);
                ++commands;
                if (which == 0) gd_stop(&c, value(uniform() * 2.0));
                else if (which == 1) gd_resume(&c);
                else if (which == 2) { gd_emergency_stop(&c, GD_HOLD, (gd_real)0.3); ++emergencies; }
                else if (which == 3) { gd_emergency_stop(&c, (int)(next() % 4), value(uniform())); ++emergencies; }
                else if (which == 4) gd_reset(&c, value(uniform() * v_top * 1.2), value(uniform() * 4.0 - 2.0));
                else gd_setpoints_now(&c, &s);
                gd_setpoints_now(&c, &s);
                check(&s, input);
                continue;
            }
            if (r < 0.012) dt = 0.0;
            else if (r < 0.012 + hostile) dt = pick(odd, odd_count);
            else if (r < 0.1) dt = 0.0005 + 0.05 * uniform();
            speed += (target - speed) * 0.002 + (uniform() - 0.5) * 0.05;
            if (uniform() < 0.002) target = uniform() * 1.3 * v_top;
            distance += (dt > 0.0 && dt < 1.0 ? dt : 0.0) * speed;
            if (use_distance) status = gd_update_distance(&c, value(dt), value(distance), &s);
            else if (uniform() < 0.01) status = gd_update(&c, value(dt), &s);
            else status = gd_update_speed(&c, value(dt), value(speed), &s);
            if (status == GD_OK) {
                ++ticks;
                faults += s.fault;
                check(&s, input);
                if (s.fault && uniform() < 0.02) gd_reset(&c, (gd_real)speed, (gd_real)NAN);   /* and go on */
            } else {
                gd_setpoints_now(&c, &s);
                check(&s, input);
            }
        }
    }
    printf("inputs %ld runs %ld ticks %ld commands %ld emergencies %ld fault_ticks %ld refused_configs %ld\n",
           input, runs, ticks, commands, emergencies, faults, refused);
    return 0;
}
