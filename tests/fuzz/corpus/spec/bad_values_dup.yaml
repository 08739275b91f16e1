# expect: bad_values_dup.yaml:8:7: axis 'load': duplicate value '0.2 kN s/m' (the same as '200' at line 6, column 7)
model: otto
axes:
  load:
    values:
    - 200
    - 395
    - 0.2 kN s/m
