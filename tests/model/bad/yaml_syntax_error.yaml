name: bad
stages: [{type: segment, name: seg1
