# expect: bad_deep.yaml:4:86: nested deeper than 64 levels
# libyaml loads deeply nested input slowly; specs never nest this deep.
model: otto
axes: {stroke: {values: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}}
