// Colours of the scene: an entity's `hasColor` in the robot's model when it names a colour,
// else one per kind of thing.

import * as THREE from "three";

const NAMED = {
  white: 0xf5f5f5, black: 0x262626, grey: 0x9a9a9a, gray: 0x9a9a9a, pink: 0xf2a0c0,
  red: 0xd9453b, green: 0x4caf50, blue: 0x3f6fd8, yellow: 0xf2d13d, orange: 0xf08a24,
  brown: 0x8b5a2b, purple: 0x8e5bd0,
};

export const TABLE = 0xc8a57a;
export const MOVABLE = 0x5fa8d3;
export const FURNITURE = 0xb0b0b0;
export const HUMAN = 0x6f8fbf;
export const ROBOT = 0x8f8f8f;
export const FALSE_BELIEF = 0xe0403a;
export const NO_BELIEF = 0xf0a030;

/** `id`'s colour by its `hasColor` fact among `facts` (statements), else `fallback`. */
export function colourOf(id, facts, fallback) {
  const prefix = `${id} hasColor "`;
  for (const statement of facts) {
    if (statement.startsWith(prefix)) {
      const name = statement.slice(prefix.length, -1).toLowerCase();
      if (name in NAMED) return new THREE.Color(NAMED[name]);
    }
  }
  return new THREE.Color(fallback);
}
