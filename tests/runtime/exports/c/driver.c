/* Test driver of the generated C controller: reads a tick history on stdin, prints the setpoints.
 *
 * Lines (numbers as text):
 *   filter HZ | limits V A | elimits V A     configuration (before init; V, A deg/s, deg/s^2; inf allowed)
 *   gnss10                                  gd_gnss_10hz_config (first: it sets the defaults too)
 *   noband                                  config.band_slew = 0 (the table read at the tracked speed)
 *   init PHASE                              gd_init with that configuration
 *   s DT SPEED | d DT DISTANCE | n DT       one tick: speed, distance or no input; prints a row
 *   stop T | shaped T EASED | held T EASED HOLD | resume | hold | stand T | reset SPEED PHASE | size
 * A row: status time whole fraction shape angle0..angle5 measured limited clipped stopping standing
 * emergency fault velocity0..velocity5 accel0..accel5 (the feed-forward).
 * With a file as its argument (``driver ROWS``) the rows go there instead, each as 30 native doubles: the text
 * rows' numbers exactly (each double as it is; the text's 17 digits read back give the same double), and
 * reading them costs ~2 CPU-s less per 200,000 ticks than parsing the text.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gait.h"

static gd_real number(const char *text) { return (gd_real)strtod(text, 0); }

/* Where the rows go as doubles (the argument), or 0: as text on stdout. */
static FILE *rows_file = 0;

static void binary_row(int status, const gd_setpoints *s) {
    double out[30];
    int k, n = 0;
    out[n++] = (double)status;
    out[n++] = (double)s->time_s;
    out[n++] = (double)s->phase_cycles;
    out[n++] = (double)s->phase_fraction;
    out[n++] = (double)s->speed_mps;
    for (k = 0; k < GD_JOINTS; ++k) out[n++] = (double)s->angles_deg[k];
    out[n++] = (double)s->measured_speed_mps;
    out[n++] = (double)s->limited;
    out[n++] = (double)s->clipped;
    out[n++] = (double)s->stopping;
    out[n++] = (double)s->standing;
    out[n++] = (double)s->emergency;
    out[n++] = (double)s->fault;
    for (k = 0; k < GD_JOINTS; ++k) out[n++] = (double)s->velocity_dps[k];
    for (k = 0; k < GD_JOINTS; ++k) out[n++] = (double)s->accel_dps2[k];
    if (fwrite(out, sizeof out[0], (size_t)n, rows_file) != (size_t)n) exit(3);
}

static void row(int status, const gd_setpoints *s) {
    int k;
    if (rows_file) {
        binary_row(status, s);
        return;
    }
    printf("%d %.17g %lld %.17g %.17g", status, (double)s->time_s, s->phase_cycles, (double)s->phase_fraction,
           (double)s->speed_mps);
    for (k = 0; k < GD_JOINTS; ++k) printf(" %.17g", (double)s->angles_deg[k]);
    printf(" %.17g %d %d %d %d %d %d", (double)s->measured_speed_mps, s->limited, s->clipped, s->stopping,
           s->standing, s->emergency, s->fault);
    for (k = 0; k < GD_JOINTS; ++k) printf(" %.17g", (double)s->velocity_dps[k]);
    for (k = 0; k < GD_JOINTS; ++k) printf(" %.17g", (double)s->accel_dps2[k]);
    printf("\n");
}

int main(int argc, char **argv) {
    static gd_controller c;
    gd_config config;
    gd_setpoints s;
    char line[256], word[32], a[64], b[64], d[64];
    int k;
    gd_default_config(&config);
    memset(&s, 0, sizeof s);
    if (argc > 1 && !(rows_file = fopen(argv[1], "wb"))) return 2;
    while (fgets(line, sizeof line, stdin)) {
        int n = sscanf(line, "%31s %63s %63s %63s", word, a, b, d);
        if (n < 1) continue;
        if (!strcmp(word, "gnss10")) gd_gnss_10hz_config(&config);
        else if (!strcmp(word, "filter")) config.speed_filter_hz = number(a);
        else if (!strcmp(word, "noband")) config.band_slew = 0;
        else if (!strcmp(word, "limits") || !strcmp(word, "elimits")) {
            for (k = 0; k < GD_JOINTS; ++k) {
                if (word[0] == 'l') { config.max_velocity_dps[k] = number(a); config.max_accel_dps2[k] = number(b); }
                else { config.emergency_velocity_dps[k] = number(a); config.emergency_accel_dps2[k] = number(b); }
            }
        } else if (!strcmp(word, "init")) printf("init %d\n", gd_init(&c, &config, number(a)));
        else if (!strcmp(word, "s")) { k = gd_update_speed(&c, number(a), number(b), &s); row(k, &s); }
        else if (!strcmp(word, "d")) { k = gd_update_distance(&c, number(a), number(b), &s); row(k, &s); }
        else if (!strcmp(word, "n")) { k = gd_update(&c, number(a), &s); row(k, &s); }
        else if (!strcmp(word, "stop")) printf("stop %.17g\n", (double)gd_stop(&c, number(a)));
        else if (!strcmp(word, "shaped")) printf("stop %.17g\n", (double)gd_stop_shaped(&c, number(a), (int)number(b)));
        else if (!strcmp(word, "held"))
            printf("stop %.17g\n", (double)gd_stop_held(&c, number(a), (int)number(b), number(d)));
        else if (!strcmp(word, "resume")) gd_resume(&c);
        else if (!strcmp(word, "hold")) printf("hold %.17g\n", (double)gd_emergency_stop(&c, GD_HOLD, (gd_real)0.3));
        else if (!strcmp(word, "stand")) printf("stand %.17g\n", (double)gd_emergency_stop(&c, GD_STAND, number(a)));
        else if (!strcmp(word, "reset")) printf("reset %d\n", gd_reset(&c, number(a), number(b)));
        else if (!strcmp(word, "size")) printf("size %lu\n", (unsigned long)sizeof(gd_controller));
    }
    if (rows_file && fclose(rows_file)) return 3;
    return 0;
}
