# Voice profile "slow". Slower, with longer gaps between words.
# voice: espeak-ng voice (espeak-ng --voices); rate: words per minute (80..450);
# pitch: 0..99; volume: amplitude 0..200; word_gap: pause between words in 10 ms units
# (0..100); language: en, es or nb (the message language this voice is meant for; when
# speech.language differs, the espeak-ng voice of that language is used with these settings).
voice: en
rate: 130
pitch: 45
volume: 100
word_gap: 2
language: en
