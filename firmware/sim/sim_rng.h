/* sim_rng: deterministic pseudo-random numbers for the plant simulator.
 * xoshiro256** seeded by splitmix64; same seed -> same stream on every host. */
#ifndef SIM_RNG_H
#define SIM_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} sim_rng_t;

/* Seed the generator; any seed (including 0) gives a valid state. */
void sim_rng_seed(sim_rng_t *rng, uint64_t seed);
/* Next 64 random bits. */
uint64_t sim_rng_next(sim_rng_t *rng);
/* Uniform double in [0, 1). */
double sim_rng_uniform(sim_rng_t *rng);
/* Standard normal deviate (Box-Muller, one value per call). */
double sim_rng_gauss(sim_rng_t *rng);

#endif
