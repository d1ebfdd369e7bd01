# The paper's two-floor home (Experiment 1). Robots cannot move between floors.
# Object rooms are the bold cells of the paper's probability tables (Robot1, Robot2).
name: paper_house
description: Two-floor home of the paper's Experiment 1; robot1 on 1F, robot2 on 2F.
zones:
  - id: 1F
    gather: entrance
    rooms:   # in the paper's learning order
      - {id: entrance,    rect: [0, 0, 3, 3],  words: [entrance, door, shoes, shoe_rack, umbrella]}
      - {id: dining,      rect: [3, 0, 7, 4],  words: [dining, table, chair, dishes]}
      - {id: living_room, rect: [3, 4, 8, 9],  words: [living_room, sofa, tv, couch]}
      - {id: office_room, rect: [0, 3, 3, 8],  words: [office_room, desk, computer, bookshelf]}
      - {id: kitchen,     rect: [7, 0, 11, 4], words: [kitchen, sink, refrigerator, stove]}
    doors:
      - [entrance, dining]
      - [entrance, office_room]
      - [dining, kitchen]
      - [dining, living_room]
      - [office_room, living_room]
  - id: 2F
    gather: front_of_stairs
    rooms:
      - {id: front_of_stairs, rect: [0, 0, 3, 3],    words: [front_of_stairs, stairs, landing]}
      - {id: corridor,        rect: [3, 0, 12, 2],   words: [corridor, hallway, hall]}
      - {id: bathroom,        rect: [7, 2, 9.5, 6],  words: [bathroom, bath, washbasin, mirror]}
      - {id: child_room,      rect: [3, 2, 7, 6],    words: [child_room, toy, shelf, toy_box, bunk_bed]}
      - {id: parent_room,     rect: [9.5, 2, 12, 6], words: [parent_room, bed, wardrobe, closet]}
    doors:
      - [front_of_stairs, corridor]
      - [corridor, bathroom]
      - [corridor, child_room]
      - [corridor, parent_room]
robots:
  - {id: robot1, zone: 1F, start: entrance, skills: [navigation, object_detection, pick, place]}
  - {id: robot2, zone: 2F, start: front_of_stairs, skills: [navigation, object_detection, pick, place]}
objects:
  # 1F (Robot1's table)
  - {id: pitcher_base, room: dining,      placement: commonsense, aliases: [pitcher, pitcher base, jug, water pitcher]}
  - {id: bowl,         room: dining,      placement: commonsense, aliases: [bowls]}
  - {id: plate,        room: living_room, placement: hard,        aliases: [plates, dish]}
  - {id: coffee,       room: office_room, placement: hard,        aliases: [coffee can, coffee jar, coffee beans]}
  - {id: towel,        room: office_room, placement: hard,        aliases: [towels]}
  - {id: penguin_doll, room: living_room, placement: hard,        aliases: [penguin doll, penguin, stuffed penguin]}
  - {id: sheep_doll,   room: living_room, placement: hard,        aliases: [sheep doll, sheep, stuffed sheep]}
  - {id: pudding_box,  room: living_room, placement: hard,        aliases: [pudding box, pudding]}
  - {id: fruits_juice, room: living_room, placement: hard,        aliases: [fruits juice, fruit juice, juice, juice box]}
  - {id: tooth_paste,  room: kitchen,     placement: hard,        aliases: [toothpaste, tooth paste]}
  - {id: apple,        room: kitchen,     placement: commonsense, aliases: [apples]}
  - {id: orange,       room: kitchen,     placement: commonsense, aliases: [oranges]}
  - {id: muscat,       room: kitchen,     placement: commonsense, aliases: [muscats, grapes, grape, muscat grapes]}
  # 2F (Robot2's table)
  - {id: car_toy,      room: front_of_stairs, placement: hard,        aliases: [car toy, toy car, model car, car]}
  - {id: airplane_toy, room: bathroom,        placement: hard,        aliases: [airplane toy, toy airplane, toy plane, airplane, aeroplane]}
  - {id: body_sponge,  room: bathroom,        placement: commonsense, aliases: [body sponge, sponge, bath sponge]}
  - {id: bath_slipper, room: bathroom,        placement: commonsense, aliases: [bath slipper, bath slippers, slippers, slipper]}
  - {id: truck_toy,    room: child_room,      placement: commonsense, aliases: [truck toy, toy truck, truck]}
  - {id: pig_doll,     room: child_room,      placement: commonsense, aliases: [pig doll, pig, stuffed pig, piggy]}
  - {id: cracker_box,  room: child_room,      placement: hard,        aliases: [cracker box, crackers, cracker]}
  - {id: chips_bag,    room: child_room,      placement: hard,        aliases: [chips bag, bag of chips, chips, crisps, potato chips]}
  - {id: cup,          room: parent_room,     placement: hard,        aliases: [cups, mug]}
  - {id: banana,       room: parent_room,     placement: hard,        aliases: [bananas]}
  - {id: treatments,   room: parent_room,     placement: commonsense, aliases: [treatment, medicine, medicines, medication, pills, first aid kit]}
simulator:
  speed: 0.5            # m/s
  durations: {navigation: 2.0, object_detection: 3.0, pick: 8.0, place: 5.0}   # s; navigation adds travel
  failure: {navigation: 0.0, object_detection: 0.05, pick: 0.15, place: 0.0}
learning:
  visits_per_room: 30
  words_per_session: [1, 3]
  noise_words: [here, this, room, place, over_there]
  noise_word_rate: 0.2
  miss_rate: 0.2
  false_positive_rate: 0.02
