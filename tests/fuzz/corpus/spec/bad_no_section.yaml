# expect: bad_no_section.yaml:2:1: nothing to run: missing one of 'axes', 'design' or 'cases'
model: otto
parameters: {mass: 5 kg}
