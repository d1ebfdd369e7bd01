# A two-floor home where two robots share the ground floor, a slow robot works upstairs and a
# scout (no arm) watches the west side of the ground floor. Robots cannot change floors.
# Zones may overlap: "west" lists rooms of "ground" by id. See docs/fleets-of-many.md.
name: shared_floor_home
description: Two robots share the ground floor (one carries two objects), a slow robot upstairs, a scout on the ground floor's west side.
zones:
  - id: ground
    gather: entrance
    rooms:
      - {id: entrance,    rect: [0, 0, 3, 3],    words: [entrance, door, shoe_rack, coat_hook]}
      - {id: living_room, rect: [3, 0, 9, 5],    words: [living_room, sofa, tv, couch]}
      - {id: kitchen,     rect: [9, 0, 13, 4],   words: [kitchen, sink, stove, fridge]}
      - {id: dining,      rect: [9, 4, 13, 8],   words: [dining, table, chairs]}
      - {id: office,      rect: [0, 3, 3, 8],    words: [office, desk, computer, printer]}
      - {id: laundry,     rect: [13, 0, 16, 4],  words: [laundry, washer, dryer, basket]}
      - {id: garden_room, rect: [3, 5, 9, 9],    words: [garden_room, plants, glass_door]}
    doors:
      - [entrance, living_room]
      - [entrance, office]
      - [living_room, kitchen]
      - [living_room, garden_room]
      - [kitchen, dining]
      - [kitchen, laundry]
      - [office, garden_room]
  - id: west
    gather: entrance
    rooms: [entrance, office, living_room, garden_room]
    doors:
      - [entrance, living_room]
      - [entrance, office]
      - [living_room, garden_room]
      - [office, garden_room]
  - id: upstairs
    gather: landing
    rooms:
      - {id: landing,   rect: [0, 0, 3, 3],  words: [landing, stairs]}
      - {id: bedroom,   rect: [3, 0, 8, 5],  words: [bedroom, bed, wardrobe]}
      - {id: bathroom,  rect: [0, 3, 3, 6],  words: [bathroom, bath, mirror]}
      - {id: study,     rect: [8, 0, 12, 5], words: [study, bookshelf, armchair]}
    doors:
      - [landing, bedroom]
      - [landing, bathroom]
      - [bedroom, study]
robots:
  - {id: robot1, zone: ground, start: entrance}
  - {id: robot2, zone: ground, start: kitchen, capacity: 2}
  - {id: robot3, zone: upstairs, start: landing, speed: 0.3}
  - {id: scout, zone: west, start: entrance, speed: 0.8, skills: [navigation, object_detection]}
objects:
  - {id: kettle,       room: kitchen,     placement: commonsense, aliases: [electric kettle]}
  - {id: mug,          room: dining,      placement: commonsense, aliases: [mugs, coffee mug]}
  - {id: bread,        room: kitchen,     placement: commonsense, aliases: [loaf, loaf of bread]}
  - {id: remote,       room: living_room, placement: commonsense, aliases: [remote control, tv remote]}
  - {id: stapler,      room: office,      placement: commonsense, aliases: [staplers]}
  - {id: umbrella,     room: entrance,    placement: commonsense, aliases: [umbrellas, brolly]}
  - {id: detergent,    room: laundry,     placement: commonsense, aliases: [washing powder, soap powder]}
  - {id: watering_can, room: garden_room, placement: commonsense, aliases: [watering can]}
  - {id: scissors,     room: office,      placement: hard,        aliases: [pair of scissors]}
  - {id: blanket,      room: living_room, placement: commonsense, aliases: [throw, blankets]}
  - {id: toothbrush,   room: bathroom,    placement: commonsense, aliases: [toothbrushes]}
  - {id: pillow,       room: bedroom,     placement: commonsense, aliases: [pillows, cushion]}
  - {id: novel,        room: study,       placement: commonsense, aliases: [book, paperback]}
  - {id: slippers,     room: bedroom,     placement: hard,        aliases: [slipper, house shoes]}
simulator:
  speed: 0.5
