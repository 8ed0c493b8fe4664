# yaml-language-server: $schema=../schema/scenario.schema.json
# The paper study's `full noise` case (Gaussian noise on the measured state, no filter) flown
# on 20 noise draws instead of the one draw of the paper study: with one sample, which laws
# diverge there is the outcome of a single draw (a change of the last bits of the arithmetic
# is enough to turn one law's drift into a recovery), so the verdict is read over draws.
extends: paper-study-tuned.yaml
name: 'F450 quadrotor, paper study tuned gains: the full noise case over 20 noise draws'
monte_carlo:
  samples: 20
cases:
  - name: full noise
    description: the paper study's full noise case (same noise levels), 20 draws
    disturbances:
      noise: {position_std_m: 0.01, velocity_std_m_s: 0.02, angle_std_rad: 0.002,
              rate_std_rad_s: 0.005}
