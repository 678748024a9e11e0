# The dynamic-MRI validation with the source's quadriceps tone (4 x 7.5 N) and no other muscle
# tone: the knee as it ran before the relaxed leg's tone (docs/knee_passive_envelope.md, "The
# relaxed leg's muscle tone", the first column of its table).
#   python scenarios/dynamic_mri_loop.py scenarios/dynamic_mri_validation_source_tone.yaml
extends: dynamic_mri_validation.yaml
name: dynamic_mri_validation_source_tone
knee:
  quadriceps: {force_per_line: 7.5 N}
  # A share of 0 takes a muscle out (the muscles of the file this one extends merge in).
  muscle_tone:
    muscles: {recfem_r: 0, vasmed_r: 0, vaslat_r: 0, vasint_r: 0, bflh_r: 0, bfsh_r: 0,
              semimem_r: 0, semiten_r: 0, grac_r: 0, sart_r: 0, tfl_r: 0, gaslat_r: 0,
              gasmed_r: 0}
