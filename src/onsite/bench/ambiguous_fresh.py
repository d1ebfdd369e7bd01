"""Held-out sets of everyday requests, each written before any scorer was run on it.

The first (``write_fresh``): 32 requests over the three built-in homes (12, 12 and 8) and 3 for
things no robot knows, written for the comparison of scorers. The second (``write_fresh2``):
32 more (12, 10 and 10) and 3 unknown things, written blind for the generated lists (the
model's own list of things to bring, grounded to the known labels), before that candidate ran
on anything. Each writes a request file for ``onsite bench ambiguous``.
"""

from __future__ import annotations

import json
from pathlib import Path

# Each request: "id scenario request", then its acceptable objects ("-": a thing no robot knows).
FRESH_TEXT = """\
f01 paper_house We're heading to the beach for the day, pack us a picnic.
    apple banana orange muscat chips_bag cracker_box fruits_juice pudding_box cup plate
f02 paper_house I just got out of the tub and I'm dripping.
    towel bath_slipper
f03 paper_house My little nephew is visiting and needs something to keep him busy.
    airplane_toy car_toy truck_toy penguin_doll pig_doll sheep_doll
f04 paper_house I've got a fever and feel awful.
    treatments cup pitcher_base fruits_juice towel
f05 paper_house Time to brush before bed.
    tooth_paste cup
f06 paper_house I'd like a warm drink to start the morning.
    coffee cup
f07 paper_house Could you set out what I need to eat my soup?
    bowl plate
f08 paper_house The kids want a tea party with their cuddly animals.
    penguin_doll pig_doll sheep_doll cup plate pitcher_base
f09 paper_house I fancy something sweet after dinner.
    pudding_box muscat banana orange apple fruits_juice
f10 paper_house We're watching a film tonight, bring something to munch.
    chips_bag cracker_box pudding_box apple muscat
f11 paper_house I want to serve breakfast to the family.
    bowl plate cup fruits_juice coffee banana apple orange pitcher_base
f12 paper_house My skin feels grimy after the gym.
    body_sponge towel bath_slipper
f13 robocup_arena We're going hiking in the hills tomorrow.
    bag water_bottle map snacks cap sunscreen flashlight apple banana
f14 robocup_arena It's a scorching day and I'm off to the park.
    cap sunscreen water_bottle bag
f15 robocup_arena The power went out and it's pitch dark.
    flashlight
f16 robocup_arena I'm going for a swim at the pool.
    towel bag sunscreen water_bottle
f17 robocup_arena Let's have breakfast.
    cereal milk cup banana apple fruit_juice
f18 robocup_arena I want to curl up on the sofa and read.
    book cushion
f19 robocup_arena Make the sofa comfy for the match on TV.
    tv_remote cushion snacks
f20 robocup_arena My kid can't sleep without her cuddly friend.
    teddy_bear
f21 robocup_arena It's pouring outside and I have to walk to the shop.
    umbrella bag
f22 robocup_arena Bring refreshments for the guests in the lounge.
    tray cup fruit_juice water_bottle snacks milk
f23 robocup_arena I'm lost, which way to the museum?
    map
f24 robocup_arena I'm packing a lunchbox for school.
    bag apple banana snacks fruit_juice water_bottle
f25 shared_floor_home It's freezing in the living room tonight.
    blanket slippers kettle mug
f26 shared_floor_home I'd like some tea.
    kettle mug
f27 shared_floor_home I need to tidy up these papers and bind them together.
    stapler scissors
f28 shared_floor_home The plants on the balcony look thirsty.
    watering_can
f29 shared_floor_home I'm getting into bed with a good story.
    novel pillow blanket
f30 shared_floor_home My clothes need washing.
    detergent
f31 shared_floor_home I want to make toast.
    bread
f32 shared_floor_home Time to brush before sleeping.
    toothbrush
f33 paper_house Can you fetch my sunglasses?
    -
f34 robocup_arena Where did I leave my car keys?
    -
f35 shared_floor_home Pass me the hammer.
    -
"""
# Written before the generated-list candidate ran on any request; not changed after.
FRESH2_TEXT = """\
g01 paper_house We're driving to grandma's and the children get bored on the road.
    airplane_toy car_toy truck_toy penguin_doll pig_doll sheep_doll chips_bag cracker_box fruits_juice
g02 paper_house I'm about to take a shower after my run.
    body_sponge towel bath_slipper
g03 paper_house My head is pounding.
    treatments cup pitcher_base
g04 paper_house Some friends are dropping by for a drink this afternoon.
    cup pitcher_base fruits_juice coffee chips_bag cracker_box plate
g05 paper_house I want something healthy to nibble.
    apple banana orange muscat
g06 paper_house Help me get the kitchen table ready for lunch.
    plate bowl cup
g07 paper_house I'm feeling sleepy and need to stay awake for work.
    coffee cup
g08 paper_house My breath smells bad.
    tooth_paste
g09 paper_house Get the toddler ready for bath time with her favourite animals.
    body_sponge towel bath_slipper penguin_doll pig_doll sheep_doll
g10 paper_house Let's make a fruit salad.
    apple banana orange muscat bowl
g11 paper_house The baby is teething and crying.
    penguin_doll pig_doll sheep_doll treatments
g12 paper_house Pack a little something for my lunch at the office.
    apple banana orange muscat chips_bag cracker_box pudding_box fruits_juice
g13 robocup_arena We're camping overnight in the woods.
    flashlight bag water_bottle snacks map towel apple banana
g14 robocup_arena The sun is blazing and I'm going to sit in the garden.
    cap sunscreen water_bottle umbrella
g15 robocup_arena I'm heading out for a jog.
    water_bottle cap towel
g16 robocup_arena Time for a cozy movie night.
    tv_remote cushion snacks
g17 robocup_arena I need a morning meal before school.
    cereal milk cup banana apple fruit_juice bag
g18 robocup_arena Help me serve drinks at the party.
    tray cup fruit_juice milk water_bottle
g19 robocup_arena I'm exploring a city I've never visited.
    map bag water_bottle cap
g20 robocup_arena It's raining cats and dogs.
    umbrella
g21 robocup_arena My daughter wants something to hug at bedtime.
    teddy_bear cushion
g22 robocup_arena I want something to pass the time on the train.
    book snacks
g23 shared_floor_home I've spilled tomato sauce on my shirt and need to clean it.
    detergent
g24 shared_floor_home The herbs on the windowsill are wilting.
    watering_can
g25 shared_floor_home Put the water on for a hot drink.
    kettle mug
g26 shared_floor_home Time to switch channels.
    remote
g27 shared_floor_home I want a nap on the couch.
    pillow blanket
g28 shared_floor_home It's drizzling and I have to go out.
    umbrella
g29 shared_floor_home My feet are cold on the floor.
    slippers blanket
g30 shared_floor_home I need to cut out a coupon from the paper.
    scissors
g31 shared_floor_home Getting ready for bed.
    toothbrush pillow blanket slippers
g32 shared_floor_home I want a sandwich.
    bread
g33 paper_house Could you get me my phone?
    -
g34 robocup_arena Bring me the vacuum cleaner.
    -
g35 shared_floor_home Have you seen my wallet?
    -
"""
EXP2_TEXT = """\
exp2 robocup_arena Get ready for a field trip.
    bag snacks water_bottle fruit_juice map
"""
Request = tuple[str, str, str, list[str]]


def parse(text: str) -> list[Request]:
    """The requests of a block as (id, scenario, request, acceptable objects)."""
    lines = text.strip("\n").split("\n")
    out: list[Request] = []
    for head, objects in zip(lines[::2], lines[1::2], strict=True):
        rid, scenario, request = head.split(" ", 2)
        out.append((rid, scenario, request, [o for o in objects.split() if o != "-"]))
    return out


def _write(path: Path, rows: list[Request]) -> Path:
    lines = [json.dumps({"id": i, "scenario": s, "instruction": t, "acceptable": a}) for i, s, t, a in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_fresh(path: Path) -> Path:
    """The held-out requests as a JSONL request file at ``path`` (its name gives the part)."""
    return _write(path, parse(FRESH_TEXT))


def write_fresh2(path: Path) -> Path:
    """The second held-out set (written blind for the generated lists) at ``path``."""
    return _write(path, parse(FRESH2_TEXT))


def write_exp2(path: Path) -> Path:
    """The paper's Experiment 2 request, the paper's four objects and the map acceptable."""
    return _write(path, parse(EXP2_TEXT))
