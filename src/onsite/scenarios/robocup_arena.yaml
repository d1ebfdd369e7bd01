# A RoboCup @Home DSPL-style domestic arena (the paper's Experiment 2), one floor.
# Two robots, each responsible for its own zone; both deliver to the shared `gather` area,
# which is defined in zone A and listed by id in zone B.
name: robocup_arena
description: RoboCup @Home-style arena of Experiment 2; robot1 and robot2 share the gather area.
zones:
  - id: A
    gather: gather
    rooms:
      - {id: gather,      rect: [4, 3, 6, 7],  words: [gather, gathering_area, meeting_point]}
      - {id: entrance,    rect: [0, 0, 4, 3],  words: [entrance, door, coat_rack, shoe_rack]}
      - {id: living_room, rect: [0, 3, 4, 7],  words: [living_room, sofa, tv, coffee_table]}
      - {id: bedroom,     rect: [0, 7, 4, 10], words: [bedroom, bed, wardrobe, nightstand]}
    doors:
      - [entrance, living_room]
      - [living_room, bedroom]
      - [living_room, gather]
  - id: B
    gather: gather
    rooms:
      - gather
      - {id: kitchen,     rect: [6, 0, 10, 4], words: [kitchen, fridge, sink, cupboard]}
      - {id: dining_room, rect: [6, 4, 10, 7], words: [dining_room, dining_table, chairs]}
      - {id: study,       rect: [6, 7, 10, 10], words: [study, desk, bookcase, lamp]}
    doors:
      - [gather, kitchen]
      - [gather, dining_room]
      - [dining_room, study]
robots:
  - {id: robot1, zone: A, start: gather, skills: [navigation, object_detection, pick, place]}
  - {id: robot2, zone: B, start: gather, skills: [navigation, object_detection, pick, place]}
objects:
  # zone A (robot1)
  - {id: bag,          room: entrance,    placement: commonsense, aliases: [backpack, rucksack, school bag]}
  - {id: cap,          room: entrance,    placement: commonsense, aliases: [hat, baseball cap]}
  - {id: umbrella,     room: entrance,    placement: commonsense, aliases: [brolly]}
  - {id: snacks,       room: living_room, placement: hard,        aliases: [snack, crisps, chips, cookies]}
  - {id: tv_remote,    room: living_room, placement: commonsense, aliases: [remote, remote control]}
  - {id: cushion,      room: living_room, placement: commonsense, aliases: [pillow]}
  - {id: teddy_bear,   room: bedroom,     placement: commonsense, aliases: [teddy, stuffed bear]}
  - {id: towel,        room: bedroom,     placement: hard,        aliases: [towels, hand towel]}
  - {id: sunscreen,    room: bedroom,     placement: hard,        aliases: [sun cream, sunblock]}
  # zone B (robot2)
  - {id: water_bottle, room: kitchen,     placement: commonsense, aliases: [water bottle, bottle of water, water]}
  - {id: fruit_juice,  room: kitchen,     placement: commonsense, aliases: [fruit juice, juice, orange juice]}
  - {id: cup,          room: kitchen,     placement: commonsense, aliases: [mug, cups]}
  - {id: milk,         room: kitchen,     placement: commonsense, aliases: [milk carton]}
  - {id: cereal,       room: dining_room, placement: hard,        aliases: [cereal box, cornflakes]}
  - {id: apple,        room: dining_room, placement: commonsense, aliases: [apples]}
  - {id: banana,       room: dining_room, placement: commonsense, aliases: [bananas]}
  - {id: book,         room: study,       placement: commonsense, aliases: [books, novel]}
  - {id: map,          room: study,       placement: hard,        aliases: [city map, road map]}
  - {id: flashlight,   room: study,       placement: hard,        aliases: [torch]}
  # the shared gather area
  - {id: tray,         room: gather,      aliases: [serving tray]}
simulator:
  speed: 0.5
  durations: {navigation: 2.0, object_detection: 3.0, pick: 8.0, place: 5.0}
  failure: {navigation: 0.0, object_detection: 0.05, pick: 0.1, place: 0.0}
learning:
  visits_per_room: 30
  words_per_session: [1, 3]
  noise_words: [here, this, room, place]
  noise_word_rate: 0.2
  miss_rate: 0.2
  false_positive_rate: 0.02
