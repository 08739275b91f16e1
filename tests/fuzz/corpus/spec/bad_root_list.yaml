# expect: bad_root_list.yaml:2:1: a spec is a mapping of keys (model:, axes:, ...), found a list
- model: otto
