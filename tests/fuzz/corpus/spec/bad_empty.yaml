# expect: bad_empty.yaml:1:1: the spec is empty: it needs at least 'model:' and one of 'axes:', 'design:', 'cases:' or 'optimize:'
