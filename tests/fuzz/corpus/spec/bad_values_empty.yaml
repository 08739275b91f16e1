# expect: bad_values_empty.yaml:4:18: axis 'load': values: the list is empty
model: otto
axes:
  load: {values: []}
